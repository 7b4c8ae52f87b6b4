// Speed of the simulation and of the estimator.
//   build/tests/bench/radsearch-bench-sim
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <string>

#include "models/estimate/ml_estimator.h"
#include "models/estimate/running_estimator.h"
#include "models/session/search_session.h"
#include "models/sim/radiation_field.h"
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

// The planner's running estimate after each measurement of a search `m` on `area`
// (warm-started from the previous one, as a session does); items/s counts estimates.
void RunEstimates(benchmark::State& state, const Area& area, const std::vector<Measurement>& m) {
  const CandidateGrid grid(area);
  auto warm = std::make_unique<float[]>(static_cast<size_t>(grid.num_candidates()));
  for (auto _ : state) {
    SearchState search(area);
    std::fill(warm.get(), warm.get() + grid.num_candidates(), 0.0f);
    for (const Measurement& x : m) {
      (void)search.Observe(x);
      benchmark::DoNotOptimize(EstimateRunning(grid, search, {}, warm.get()));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(m.size()));
  state.SetLabel(std::to_string(m.size()) + " estimates per search; items/s = estimates/s");
}

// 20 measurements of a random walk on a one-wall training area (10 x 10).
void BM_RunningEstimate(benchmark::State& state) {
  const Scenario sc = TrainingScenarios().Generate(3);
  RunEstimates(state, sc.area, RandomWalk(sc, 20));
}
BENCHMARK(BM_RunningEstimate)->Unit(benchmark::kMicrosecond);

// 64 x 64, empty: 100 measurements on a staircase from (0, 0) towards a 1000 cps source
// at (50.3, 50.6), each at a new node.
std::vector<Measurement> Staircase64(const Area& area) {
  const Point source{50.3, 50.6};
  std::vector<Measurement> m;
  for (int i = 0; i < 100; ++i) {
    const Cell c{(i + 1) / 2, i / 2};
    m.push_back({c, 25.0 + 1000.0 * InverseSquareGain(area, c, source), 1.0});
  }
  return m;
}

void BM_RunningEstimate64(benchmark::State& state) {
  const Area area = Area::Empty(64, 64);
  RunEstimates(state, area, Staircase64(area));
}
BENCHMARK(BM_RunningEstimate64)->Unit(benchmark::kMillisecond);

// The fit the stopping rule takes at a candidate stop, on that 64 x 64 search.
void BM_EstimateSource64(benchmark::State& state) {
  const Area area = Area::Empty(64, 64);
  const std::vector<Measurement> m = Staircase64(area);
  for (auto _ : state) benchmark::DoNotOptimize(EstimateSource(area, m));
  state.SetLabel("100 measurements, 0.1 m grid, 64 x 64");
}
BENCHMARK(BM_EstimateSource64)->Unit(benchmark::kMillisecond);

// The same fit over the stopping rule's window (kStopFitWindow) around the last node.
void BM_EstimateSource64Window(benchmark::State& state) {
  const Area area = Area::Empty(64, 64);
  const std::vector<Measurement> m = Staircase64(area);
  MlEstimatorOptions o;
  o.window_center = m.back().position;
  o.window_radius = kStopFitWindow;
  for (auto _ : state) benchmark::DoNotOptimize(EstimateSource(area, m, o));
  state.SetLabel("100 measurements, 0.1 m grid, 4 m window on 64 x 64");
}
BENCHMARK(BM_EstimateSource64Window)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace radsearch

BENCHMARK_MAIN();
