// Speed of the simulation and of the estimator.
//   build/tests/bench/radsearch-bench-sim
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>

#include "models/estimate/ml_estimator.h"
#include "models/estimate/running_estimator.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"

namespace radsearch {
namespace {

// Environment steps per second on one core: random moves over training scenarios
// (one wall each), resetting when an episode ends.
void BM_SearchEnvStep(benchmark::State& state) {
  const TrainingScenarios gen;
  SearchEnv env;
  std::uint64_t episode = 0;
  Scenario sc = gen.Generate(episode);
  (void)env.Reset(sc.area, sc.spec);
  Rng rng(1);
  for (auto _ : state) {
    if (env.done()) {
      sc = gen.Generate(++episode);
      (void)env.Reset(sc.area, sc.spec);
    }
    benchmark::DoNotOptimize(env.Step(static_cast<Move>(rng() % 4)));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SearchEnvStep);

// `count` measurements of a seeded random walk on one of the one-wall training areas.
std::vector<Measurement> RandomWalk(const Scenario& sc, size_t count) {
  SearchEnvOptions o;
  o.end_at_source = false;
  SearchEnv env(o);
  (void)env.Reset(sc.area, sc.spec);
  std::vector<Measurement> m = {env.first_measurement()};
  Rng rng(2);
  while (m.size() < count) m.push_back(env.Step(static_cast<Move>(rng() % 4)).measurement);
  return m;
}

// The maximum-likelihood estimate from 100 measurements on the one-wall training areas.
void BM_EstimateSource100(benchmark::State& state) {
  const Scenario sc = TrainingScenarios().Generate(3);
  const std::vector<Measurement> m = RandomWalk(sc, 100);
  for (auto _ : state) benchmark::DoNotOptimize(EstimateSource(sc.area, m));
  state.SetLabel("100 measurements, 0.1 m grid");
}
BENCHMARK(BM_EstimateSource100)->Unit(benchmark::kMillisecond);

// The planner's running estimate after each measurement of one search (warm-started from
// the previous one, as a session does): 20 measurements along a walk on the one-wall
// training areas (items/s counts estimates).
void BM_RunningEstimate(benchmark::State& state) {
  const Scenario sc = TrainingScenarios().Generate(3);
  const std::vector<Measurement> m = RandomWalk(sc, 20);
  const CandidateGrid grid(sc.area);
  auto warm = std::make_unique<float[]>(static_cast<size_t>(grid.num_candidates()));
  for (auto _ : state) {
    SearchState search(sc.area);
    std::fill(warm.get(), warm.get() + grid.num_candidates(), 0.0f);
    for (const Measurement& x : m) {
      (void)search.Observe(x);
      benchmark::DoNotOptimize(EstimateRunning(grid, search, {}, warm.get()));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(m.size()));
  state.SetLabel("time per search of 20 estimates; items/s = estimates/s");
}
BENCHMARK(BM_RunningEstimate)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace radsearch

BENCHMARK_MAIN();
