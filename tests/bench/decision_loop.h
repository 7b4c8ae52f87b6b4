// The loop of a decision benchmark: one measurement taken in and one move chosen per
// iteration, over seeded searches for a 1000 cps source on one area.
#ifndef RADSEARCH_TESTS_BENCH_DECISION_LOOP_H_
#define RADSEARCH_TESTS_BENCH_DECISION_LOOP_H_

#include <benchmark/benchmark.h>

#include <algorithm>
#include <optional>

#include "models/policy/policy.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"

namespace radsearch {

// Plays searches with `policy` on `area` (start at the corner, step limit 4 x the side), the
// background known to within `background_uncertainty`; only NextMove is timed. Sets the
// counter "bytes": the policy's MemoryBytes at the end, the most a search held.
inline void PlayDecisions(benchmark::State& state, const Area& area, Policy& policy,
                          double background_uncertainty) {
  const int side = std::max(area.width(), area.height());
  const TestScenarios gen(area, {0, 0}, 1000.0);
  SearchEnvOptions o;
  o.max_steps = 4 * side;
  SearchEnv env(o);
  SearchState s(area);
  std::uint64_t episode = 0;
  std::int64_t most = 0;
  auto reset = [&] {
    const Scenario sc = gen.Generate(episode++);
    (void)env.Reset(sc.area, sc.spec);
    SearchSetup setup{sc.spec.start, std::nullopt, 1};
    setup.background_uncertainty = background_uncertainty;
    (void)policy.Reset(sc.area, setup);
    s.Reset(sc.area);
    (void)s.Observe(env.first_measurement());
  };
  reset();
  for (auto _ : state) {
    const std::optional<Move> m = policy.NextMove(s);
    state.PauseTiming();
    most = std::max(most, policy.MemoryBytes());
    const StepResult r = env.Step(*m);
    (void)s.Observe(r.measurement);
    if (env.done()) reset();
    state.ResumeTiming();
  }
  state.counters["bytes"] = static_cast<double>(most);
}

}  // namespace radsearch

#endif  // RADSEARCH_TESTS_BENCH_DECISION_LOOP_H_
