// Speed of the simulation and of the estimator.
//   build/tests/bench/radsearch-bench-sim
#include <benchmark/benchmark.h>

#include "models/estimate/ml_estimator.h"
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

// The maximum-likelihood estimate from 100 measurements on the one-wall training areas.
void BM_EstimateSource100(benchmark::State& state) {
  const TrainingScenarios gen;
  const Scenario sc = gen.Generate(3);
  SearchEnvOptions o;
  o.end_at_source = false;
  SearchEnv env(o);
  (void)env.Reset(sc.area, sc.spec);
  std::vector<Measurement> m = {env.first_measurement()};
  Rng rng(2);
  while (m.size() < 100) m.push_back(env.Step(static_cast<Move>(rng() % 4)).measurement);
  for (auto _ : state) benchmark::DoNotOptimize(EstimateSource(sc.area, m));
  state.SetLabel("100 measurements, 0.1 m grid");
}
BENCHMARK(BM_EstimateSource100)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace radsearch

BENCHMARK_MAIN();
