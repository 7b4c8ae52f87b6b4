#include "models/estimate/running_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "models/sim/radiation_field.h"
#include "models/sim/random.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"
#include "models/sim/shortest_paths.h"

namespace radsearch {
namespace {

constexpr double kBackground = 25.0;

// Expected counts (no noise) of a dwell at `c` for a source at `s`.
Measurement Exact(const Area& area, Cell c, Point s, double intensity) {
  return {c, kBackground + intensity * InverseSquareGain(area, c, s), 1.0};
}

TEST(CandidateGridTest, OneCandidatePerFreeNodeAndSymmetricKernels) {
  const Area area = OneWallArea();
  const CandidateGrid grid(area);
  EXPECT_EQ(grid.size(), area.num_nodes() - area.num_walls());
  const double* row = grid.KernelFrom({0, 0});
  EXPECT_EQ(row, grid.KernelFrom({0, 0}));  // Computed once.
  for (int k = 0; k < grid.size(); ++k) EXPECT_GE(row[k], 0.0);
  // The kernel averages over the node's square: finite even at the detector's own node.
  EXPECT_GT(row[0], 1.0);
  EXPECT_LT(row[0], 100.0);
}

TEST(CandidateGridTest, NodesBehindAWallGetNoKernel) {
  const Area area = OneWallArea();  // Wall x = 5, y = 0..5.
  const CandidateGrid grid(area);
  const double* row = grid.KernelFrom({4, 0});
  for (int k = 0; k < grid.size(); ++k) {
    if (grid.node(k) == Cell{6, 0}) {
      EXPECT_EQ(row[k], 0.0);
    }
  }
}

TEST(RunningEstimatorTest, NoMeasurementsNoEstimate) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  const SearchState state(area);
  const RunningEstimate r = EstimateRunning(grid, state, {});
  EXPECT_FALSE(r.estimate.has_signal);
  EXPECT_EQ(r.probability_at_detector, 0.0);
}

TEST(RunningEstimatorTest, BackgroundOnlyHasNoSignal) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  SearchState state(area);
  for (int x = 0; x < 6; ++x) ASSERT_TRUE(state.Observe({{x, 0}, kBackground, 1.0}).ok());
  const RunningEstimate r = EstimateRunning(grid, state, {});
  EXPECT_FALSE(r.estimate.has_signal);
  EXPECT_EQ(r.probability_at_detector, 0.0);
}

TEST(RunningEstimatorTest, ConcentratesOnTheSourceNodeAndAgreesWithAWarmStart) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  const Point source{6.1, 3.2};
  SearchState state(area);
  std::unique_ptr<float[]> warm = std::make_unique<float[]>(static_cast<size_t>(grid.size()));
  RunningEstimate last;
  // Along the bottom row, then up column 6 to the source's node.
  std::vector<Cell> path;
  for (int x = 0; x <= 6; ++x) path.push_back({x, 0});
  for (int y = 1; y <= 3; ++y) path.push_back({6, y});
  for (const Cell c : path) {
    ASSERT_TRUE(state.Observe(Exact(area, c, source, 2000.0)).ok());
    last = EstimateRunning(grid, state, {}, warm.get());
  }
  const RunningEstimate cold = EstimateRunning(grid, state, {});
  EXPECT_TRUE(last.estimate.has_signal);
  EXPECT_NEAR(last.estimate.position.x, source.x, 0.5);
  EXPECT_NEAR(last.estimate.position.y, source.y, 0.5);
  EXPECT_GT(last.probability_at_detector, 0.95);
  EXPECT_NEAR(last.estimate.position.x, cold.estimate.position.x, 1e-3);
  EXPECT_NEAR(last.probability_at_detector, cold.probability_at_detector, 1e-3);
  EXPECT_NEAR(last.estimate.intensity_cps, cold.estimate.intensity_cps,
              1e-3 * cold.estimate.intensity_cps);
  EXPECT_TRUE(std::isfinite(last.estimate.sigma_intensity));
}

TEST(RunningEstimatorTest, OneNodeAwayIsNotTheSource) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  const Point source{6.0, 3.0};
  SearchState state(area);
  for (int x = 0; x <= 5; ++x) ASSERT_TRUE(state.Observe(Exact(area, {x, 3}, source, 5000.0)).ok());
  const RunningEstimate r = EstimateRunning(grid, state, {});
  EXPECT_TRUE(r.estimate.has_signal);
  EXPECT_LT(r.probability_at_detector, 0.5);
}

// The stopping rule on seeded noisy searches along a shortest path, then standing at the
// source's node: it fires at a wrong node in at most 5 % of searches (the stated level;
// measured: 6 of 200), and at the source's node in most of the others (measured: 157 of
// 200; a source close to the border of two nodes can leave the posterior split between
// them, and the rule then waits).
TEST(RunningEstimatorTest, FalseStopsAreRare) {
  const Area area = OneWallArea();
  const CandidateGrid grid(area);
  const TestScenarios scenarios(area, {0, 0}, 500.0);
  int searches = 0;
  int false_stops = 0;
  int stopped_at_source = 0;
  for (std::uint64_t i = 0; i < 200; ++i) {
    const Scenario sc = scenarios.Generate(DeriveSeed(5, i));
    SearchEnvOptions eo;
    eo.end_at_source = false;
    SearchEnv env(eo);
    ASSERT_TRUE(env.Reset(sc.area, sc.spec).ok());
    SearchState state(area);
    ASSERT_TRUE(state.Observe(env.first_measurement()).ok());
    ++searches;
    for (int step = 0; step < 40; ++step) {
      const RunningEstimate r = EstimateRunning(grid, state, {});
      const bool at_source = env.position() == env.source_node();
      if (r.probability_at_detector >= 0.95) {
        (at_source ? stopped_at_source : false_stops)++;
        break;
      }
      // Walk the shortest path, then stay.
      std::optional<Move> next;
      for (Move m : kAllMoves) {
        const Cell n = Neighbor(env.position(), m);
        if (area.IsFree(n) && env.paths().Distance(n) < env.paths().Distance(env.position())) {
          next = m;
          break;
        }
      }
      const StepResult s = env.Step(next.value_or(Move::kUp));
      ASSERT_TRUE(state.Observe(s.measurement).ok());
    }
  }
  std::printf("stopping rule on %d searches: %d stopped at the source, %d at a wrong node\n",
              searches, stopped_at_source, false_stops);
  EXPECT_LE(false_stops, searches / 20) << false_stops << " false stops in " << searches;
  EXPECT_GE(stopped_at_source, searches * 7 / 10);
}

}  // namespace
}  // namespace radsearch
