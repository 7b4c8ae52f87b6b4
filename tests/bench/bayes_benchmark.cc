// Decision time of the bayes policy: one posterior update plus one move choice.
//   build/tests/bench/radsearch-bench-bayes
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>

#include "models/policy/bayes_policy.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"
#include "models/sim/site_layouts.h"
#include "tests/bench/decision_loop.h"

namespace radsearch {
namespace {

// PlayDecisions (decision_loop.h) with a bayes policy of `options`; returns its posterior's
// number of hypotheses.
int PlayDecisions(benchmark::State& state, const Area& area, const BayesPolicy::Options& options,
                  double background_uncertainty) {
  BayesPolicy policy(options);
  PlayDecisions(state, area, policy, background_uncertainty);
  return policy.posterior().num_hypotheses();
}

// Second argument 0: the plain distance rule (no look-ahead, spread_weight 0), 1: the default
// rule, 2: the default rule without its strong-signal term (strong_spread_weight 0), 3: the
// default rule without its look-ahead; third: the posterior's intensity levels (0 = its
// default).
void BM_BayesDecision(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  BayesPolicy::Options options;
  if (state.range(1) == 0) {
    options.lookahead = false;
    options.spread_weight = 0.0;
  }
  if (state.range(1) == 2) options.strong_spread_weight = 0.0;
  if (state.range(1) == 3) options.lookahead = false;
  if (state.range(2) > 0) options.posterior.intensity_levels = static_cast<int>(state.range(2));
  const int hypotheses = PlayDecisions(state, Area::Empty(side, side), options, 0.0);
  state.SetLabel(std::to_string(hypotheses) + " hypotheses, " +
                 std::array<const char*, 4>{"plain distance rule", "default rule",
                                            "no strong-signal term",
                                            "no look-ahead"}[state.range(1)]);
}
BENCHMARK(BM_BayesDecision)
    ->Args({10, 1, 0})
    ->Args({10, 0, 0})
    ->Args({10, 2, 0})
    ->Args({10, 3, 0})
    ->Args({10, 1, 16})
    ->Args({10, 1, 48})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BayesDecision)
    ->Args({64, 1, 0})
    ->Args({64, 0, 0})
    ->Args({64, 2, 0})
    ->Args({64, 3, 0})
    ->Args({64, 1, 16})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);

// The default rule with the background known to within about 20 % (background_uncertainty
// 0.2): the posterior integrates each hypothesis's likelihood over it.
void BM_BayesDecisionUncertainBackground(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  PlayDecisions(state, Area::Empty(side, side), {}, 0.2);
}
BENCHMARK(BM_BayesDecisionUncertainBackground)->Arg(10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BayesDecisionUncertainBackground)
    ->Arg(64)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);

// The default rule on a seeded site (first argument: 0 open, 1 obstacles, 2 floor, 3
// warehouse; second: the side), over the first 400 decisions of its searches: where walls
// hide the posterior the tour chooses targets, each a pass over free nodes x nodes holding
// mass, and the area's visibility matrix is built before the first.
void BM_BayesSiteDecision(benchmark::State& state) {
  const std::vector<SiteFamily> families = AllSiteFamilies();
  const SiteFamily family = families[static_cast<size_t>(state.range(0))];
  const int side = static_cast<int>(state.range(1));
  const Area area = *GenerateSite({family, side, side, 11});
  // Built once per layout and held, so that every search in the loop shares it.
  const std::shared_ptr<const NodeVisibility> held = NodeVisibility::For(area);
  PlayDecisions(state, area, {}, 0.0);
  state.SetLabel(SiteFamilyName(family));
}
BENCHMARK(BM_BayesSiteDecision)
    ->Args({2, 32})
    ->Args({0, 64})
    ->Args({1, 64})
    ->Args({2, 64})
    ->Args({3, 64})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(400);

}  // namespace
}  // namespace radsearch

BENCHMARK_MAIN();
