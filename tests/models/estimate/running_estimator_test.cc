#include "models/estimate/running_estimator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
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

TEST(CandidateGridTest, SixteenSubSquaresPerFreeNode) {
  const Area area = OneWallArea();
  const CandidateGrid grid(area);
  EXPECT_EQ(grid.size(), area.num_nodes() - area.num_walls());
  EXPECT_EQ(grid.num_sub_squares(), 16 * grid.size());
  EXPECT_EQ(grid.num_candidates(), 17 * grid.size());  // And one whole node each.
  // The sub-squares of a node tile its square: their centres are 0.25 m apart, the
  // outermost 0.125 m inside its border.
  const int last = grid.size() - 1;
  double sx = 0.0, sy = 0.0;
  for (int sub = 0; sub < 16; ++sub) {
    const Point c = grid.candidate(16 * last + sub);
    EXPECT_EQ(NearestNode(c), grid.node(last));
    EXPECT_LE(std::abs(c.x - grid.node(last).x), 0.375 + 1e-12);
    EXPECT_LE(std::abs(c.y - grid.node(last).y), 0.375 + 1e-12);
    sx += c.x;
    sy += c.y;
  }
  EXPECT_NEAR(sx / 16, grid.node(last).x, 1e-12);
  EXPECT_NEAR(sy / 16, grid.node(last).y, 1e-12);
  const Point whole = grid.candidate(grid.num_sub_squares() + last);
  EXPECT_EQ(NearestNode(whole), grid.node(last));
  EXPECT_EQ(SquaredDistance(whole, CenterOf(grid.node(last))), 0.0);
}

TEST(CandidateGridTest, KernelsArePointGainsAndNodeKernelsTheirMean) {
  const Area area = OneWallArea();
  const CandidateGrid grid(area);
  const CandidateGrid::Row row = grid.KernelFrom({0, 0});
  EXPECT_EQ(grid.MemoryBytes(), grid.RowBytes());
  grid.KernelFrom({0, 0});
  EXPECT_EQ(grid.MemoryBytes(), grid.RowBytes());  // Computed once.
  EXPECT_EQ(grid.RowBytes(), 6 * grid.size());
  for (int c = 0; c < grid.num_sub_squares(); ++c) {
    EXPECT_EQ(row[c], static_cast<float>(InverseSquareGain(area, {0, 0}, grid.candidate(c))));
  }
  for (int k = 0; k < grid.size(); ++k) {
    double sum = 0.0;
    for (int sub = 0; sub < 16; ++sub) {
      sum += InverseSquareGain(area, {0, 0}, grid.candidate(16 * k + sub));
    }
    EXPECT_EQ(row[grid.num_sub_squares() + k], static_cast<float>(sum / 16));  // The whole node's.
  }
  // Finite even at the detector's own node: no sub-square centre is at the node centre.
  EXPECT_GT(row[grid.num_sub_squares()], 1.0f);
  EXPECT_LT(row[grid.num_sub_squares()], 100.0f);
}

TEST(CandidateGridTest, APartlyHiddenNodeSeesOnlyItsVisibleSubSquares) {
  const Area area = OneWallArea();  // Wall x = 5, y = 0..5.
  const CandidateGrid grid(area);
  const Cell detector{4, 3};
  const CandidateGrid::Row row = grid.KernelFrom(detector);
  ASSERT_FALSE(grid.PartlyHiddenFrom(detector).empty());
  for (const int k : grid.PartlyHiddenFrom(detector)) {
    int seen = 0;
    for (int sub = 0; sub < 16; ++sub) {
      const int c = 16 * k + sub;
      EXPECT_EQ(row[c], static_cast<float>(InverseSquareGain(area, detector, grid.candidate(c))));
      seen += row[c] > 0.0f ? 1 : 0;
    }
    EXPECT_GT(seen, 0);
    EXPECT_LT(seen, 16);
  }
}

TEST(CandidateGridTest, SubSquaresBehindAWallGetNoKernel) {
  const Area area = OneWallArea();  // Wall x = 5, y = 0..5.
  const CandidateGrid grid(area);
  const CandidateGrid::Row row = grid.KernelFrom({4, 0});
  for (int c = 0; c < grid.num_candidates(); ++c) {
    if (grid.node(c / 16) == Cell{6, 0}) {
      EXPECT_EQ(row[c], 0.0f);
    }
  }
}

TEST(RunningEstimatorTest, NoMeasurementsNoEstimate) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  const SearchState state(area);
  const RunningEstimate r = EstimateRunning(grid, state, {});
  EXPECT_FALSE(r.estimate.has_signal);
  EXPECT_EQ(r.probability_near_detector, 0.0);
}

TEST(RunningEstimatorTest, BackgroundOnlyHasNoSignal) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  SearchState state(area);
  for (int x = 0; x < 6; ++x) ASSERT_TRUE(state.Observe({{x, 0}, kBackground, 1.0}).ok());
  const RunningEstimate r = EstimateRunning(grid, state, {});
  EXPECT_FALSE(r.estimate.has_signal);
  EXPECT_EQ(r.probability_near_detector, 0.0);
}

TEST(RunningEstimatorTest, ConcentratesOnTheSourceNodeAndAgreesWithAWarmStart) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  const Point source{6.1, 3.2};
  SearchState state(area);
  std::unique_ptr<float[]> warm =
      std::make_unique<float[]>(static_cast<size_t>(grid.num_candidates()));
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
  EXPECT_GT(last.probability_near_detector, 0.95);
  EXPECT_NEAR(last.estimate.position.x, cold.estimate.position.x, 1e-3);
  EXPECT_NEAR(last.probability_near_detector, cold.probability_near_detector, 1e-3);
  EXPECT_NEAR(last.estimate.intensity_cps, cold.estimate.intensity_cps,
              1e-3 * cold.estimate.intensity_cps);
  EXPECT_TRUE(std::isfinite(last.estimate.sigma_intensity));
}

// Two spots leave the source on a circle (every point of it fits noise-free counts, each with
// its own intensity); a known intensity range picks the arc, and the estimate honours it.
TEST(RunningEstimatorTest, AKnownIntensityRangePicksThePointOnTheCircle) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  const Point source{1.2, 0.9};
  SearchState state(area);
  for (Cell c : {Cell{0, 0}, Cell{1, 0}}) {
    ASSERT_TRUE(state.Observe(Exact(area, c, source, 500.0)).ok());
  }
  RunningEstimatorOptions told;
  told.min_intensity_cps = 450.0;
  told.max_intensity_cps = 550.0;
  const RunningEstimate r = EstimateRunning(grid, state, told);
  EXPECT_TRUE(r.estimate.has_signal);
  EXPECT_GE(r.estimate.intensity_cps, 450.0);
  EXPECT_LE(r.estimate.intensity_cps, 550.0);
  EXPECT_NEAR(r.estimate.position.x, source.x, 0.25);
  EXPECT_NEAR(r.estimate.position.y, source.y, 0.25);
  // Untold, the arc at other strengths is as likely: the spread covers it.
  const RunningEstimate untold = EstimateRunning(grid, state, {});
  EXPECT_GT(std::hypot(untold.spread_x, untold.spread_y), 2.0 * std::hypot(r.spread_x, r.spread_y));
}

TEST(RunningEstimatorTest, OneNodeAwayIsNotTheSource) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  const Point source{6.0, 3.0};
  SearchState state(area);
  for (int x = 0; x <= 5; ++x) ASSERT_TRUE(state.Observe(Exact(area, {x, 3}, source, 5000.0)).ok());
  const RunningEstimate r = EstimateRunning(grid, state, {});
  EXPECT_TRUE(r.estimate.has_signal);
  EXPECT_LT(r.probability_near_detector, 0.5);
}

// Seeded noisy searches on `area` that walk the shortest path to the source and then stand
// still, `steps` moves at most: `visit` sees the state after every measurement and returns
// true to end that search.
void WalkShortestPaths(
    const Area& area, double intensity, std::uint64_t seed, int searches, int steps,
    const std::function<bool(const Scenario&, const SearchEnv&, const SearchState&)>& visit) {
  const TestScenarios scenarios(area, {0, 0}, intensity);
  for (int i = 0; i < searches; ++i) {
    const Scenario sc = scenarios.Generate(DeriveSeed(seed, static_cast<std::uint64_t>(i)));
    SearchEnvOptions eo;
    eo.end_at_source = false;
    SearchEnv env(eo);
    ASSERT_TRUE(env.Reset(sc.area, sc.spec).ok());
    SearchState state(area);
    ASSERT_TRUE(state.Observe(env.first_measurement()).ok());
    for (int step = 0; step < steps && !visit(sc, env, state); ++step) {
      const Move m = env.paths().StepToward(env.position()).value_or(Move::kUp);
      ASSERT_TRUE(state.Observe(env.Step(m).measurement).ok());
    }
  }
}

// The stopping rule on seeded noisy searches along a shortest path, then standing at the
// source's node: it fires with the source farther than the reach radius (0.75 m) in at
// most 5 % of searches (the stated level; measured: 6 of 200, all within 0.84 m), never
// more than a metre away, and within reach in all the others (measured: 194 of 200). There
// the estimate is off by about its sigma (measured: 1.03 sigma rms per axis).
TEST(RunningEstimatorTest, FalseStopsAreRareAndNearMisses) {
  const Area area = OneWallArea();
  const CandidateGrid grid(area);
  const int searches = 200;
  int false_stops = 0;
  int stopped_in_reach = 0;
  double farthest = 0.0;  // Of the stops, the largest detector-source distance.
  double z2 = 0.0;        // Sum of squared errors of the estimate in its sigmas, per axis.
  WalkShortestPaths(area, 500.0, 5, searches, 40,
                    [&](const Scenario& sc, const SearchEnv& env, const SearchState& state) {
                      const RunningEstimate r = EstimateRunning(grid, state, {});
                      if (r.probability_near_detector < 0.95) return false;
                      const double d =
                          std::sqrt(SquaredDistance(CenterOf(env.position()), sc.spec.source));
                      (d <= 0.75 ? stopped_in_reach : false_stops)++;
                      farthest = std::max(farthest, d);
                      const Point e = r.estimate.position;
                      z2 += std::pow((e.x - sc.spec.source.x) / r.estimate.sigma_x, 2) +
                            std::pow((e.y - sc.spec.source.y) / r.estimate.sigma_y, 2);
                      return true;
                    });
  const double rms_z = std::sqrt(z2 / (2.0 * (stopped_in_reach + false_stops)));
  std::printf(
      "stopping rule on %d searches: %d stopped within reach, %d beyond it, farthest stop "
      "%.2f m from the source; estimate errors there %.2f sigma (rms)\n",
      searches, stopped_in_reach, false_stops, farthest, rms_z);
  EXPECT_LE(false_stops, searches / 20) << false_stops << " false stops in " << searches;
  EXPECT_LT(farthest, 1.0);
  // The estimate's sigmas are honest where the search ends: about one sigma of error.
  EXPECT_GT(rms_z, 0.7);
  EXPECT_LT(rms_z, 1.4);
  EXPECT_GE(stopped_in_reach, searches * 9 / 10);
}

// Whole-node candidates away from the detector and from clear signals change nothing that
// matters: over seeded searches, the same stopping decisions, probabilities and estimates as
// with sub-squares at every node.
TEST(RunningEstimatorTest, WholeNodesAwayFromTheSignalAgreeWithSubSquaresEverywhere) {
  const Area area = OneWallArea();
  const CandidateGrid grid(area);
  RunningEstimatorOptions everywhere;
  everywhere.sub_squares_everywhere = true;
  int compared = 0;
  int disagreements = 0;  // On the stopping decision.
  double worst_probability = 0.0;
  double worst_position = 0.0;  // In the estimate's sigmas, where it is within a node.
  WalkShortestPaths(
      area, 2000.0, 8, 40, 25, [&](const Scenario&, const SearchEnv&, const SearchState& state) {
        const RunningEstimate a = EstimateRunning(grid, state, {});
        const RunningEstimate b = EstimateRunning(grid, state, everywhere);
        const double pa = a.probability_near_detector;
        const double pb = b.probability_near_detector;
        disagreements += (pa >= 0.95) != (pb >= 0.95) ? 1 : 0;
        worst_probability = std::max(worst_probability, std::abs(pa - pb));
        const SourceEstimate& ea = a.estimate;
        const SourceEstimate& eb = b.estimate;
        if (eb.has_signal && eb.sigma_x < 0.5 && eb.sigma_y < 0.5) {
          worst_position =
              std::max({worst_position, std::abs(ea.position.x - eb.position.x) / eb.sigma_x,
                        std::abs(ea.position.y - eb.position.y) / eb.sigma_y});
        }
        ++compared;
        return pb >= 0.95;
      });
  std::printf(
      "%d estimates: probabilities within %.4f, positions pinned to a node within %.2f sigma\n",
      compared, worst_probability, worst_position);
  EXPECT_EQ(disagreements, 0);
  EXPECT_LT(worst_probability, 0.02);
  EXPECT_LT(worst_position, 0.5);
}

// A source at a corner shared by four nodes is as near to each of them (0.71 m): the rule
// fires at the first of them the detector reaches and at each of the others, and the
// estimate finds the corner.
TEST(RunningEstimatorTest, ReachesASourceAtACornerOfFourNodes) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  const Point source{1.5, 8.5};
  SearchState state(area);
  RunningEstimate r;
  for (int y = 0; y <= 8; ++y) {
    ASSERT_TRUE(state.Observe(Exact(area, {1, y}, source, 1000.0)).ok());
    r = EstimateRunning(grid, state, {});
    if (y < 7) {
      EXPECT_LT(r.probability_near_detector, 0.95) << "at (1, " << y << ")";
    }
  }
  EXPECT_GE(r.probability_near_detector, 0.95);
  // Around the corner and back: each of the four nodes is within reach.
  for (const Cell c : {Cell{1, 9}, Cell{2, 9}, Cell{2, 8}, Cell{1, 8}}) {
    ASSERT_TRUE(state.Observe(Exact(area, c, source, 1000.0)).ok());
    r = EstimateRunning(grid, state, {});
    EXPECT_GE(r.probability_near_detector, 0.95) << "at (" << c.x << ", " << c.y << ")";
  }
  // Column x = 1 alone cannot tell the source from its mirror image at x = 0.5; (2, 9) and
  // (2, 8) can.
  EXPECT_NEAR(r.estimate.position.x, source.x, 0.2);
  EXPECT_NEAR(r.estimate.position.y, source.y, 0.2);
}

// A path straight along row 5 cannot tell the source from its mirror image across the row: the
// ML fit's errors see one mode, the running estimate's spread both, and the refined estimate
// keeps the fit's position with the larger errors.
TEST(RefineEstimateTest, KeepsTheFitWithErrorsNoSmallerThanTheRunningSpread) {
  const Area area = Area::Empty(10, 10);
  const CandidateGrid grid(area);
  const Point source{6.2, 6.3};
  SearchState state(area);
  for (int x = 0; x <= 6; ++x) {
    ASSERT_TRUE(state.Observe(Exact(area, {x, 5}, source, 1000.0)).ok());
  }
  const RunningEstimate last = EstimateRunning(grid, state, {});
  ASSERT_TRUE(last.estimate.has_signal);
  const absl::StatusOr<SourceEstimate> fit = EstimateSource(area, state.history(), {});
  ASSERT_TRUE(fit.ok()) << fit.status();
  ASSERT_LT(fit->sigma_y, last.spread_y) << "the mirror image should show in the spread only";
  const absl::StatusOr<SourceEstimate> refined = RefineEstimate(area, state.history(), {}, &last);
  ASSERT_TRUE(refined.ok()) << refined.status();
  EXPECT_TRUE(refined->has_signal);
  EXPECT_DOUBLE_EQ(refined->position.x, fit->position.x);
  EXPECT_DOUBLE_EQ(refined->position.y, fit->position.y);
  EXPECT_DOUBLE_EQ(refined->intensity_cps, fit->intensity_cps);
  EXPECT_DOUBLE_EQ(refined->sigma_x, std::max(fit->sigma_x, last.spread_x));
  EXPECT_DOUBLE_EQ(refined->sigma_y, last.spread_y);
  // Without a running estimate it is the fit itself.
  const absl::StatusOr<SourceEstimate> alone = RefineEstimate(area, state.history(), {}, nullptr);
  ASSERT_TRUE(alone.ok());
  EXPECT_DOUBLE_EQ(alone->sigma_y, fit->sigma_y);
}

TEST(RefineEstimateTest, KeepsToTheBackgroundAndIntensityRangeItIsGiven) {
  const Area area = Area::Empty(10, 10);
  const Point source{1.2, 0.9};
  std::vector<Measurement> spots;
  for (Cell c : {Cell{0, 0}, Cell{1, 0}}) spots.push_back(Exact(area, c, source, 500.0));
  RunningEstimatorOptions told;
  told.min_intensity_cps = 450.0;
  told.max_intensity_cps = 550.0;
  const absl::StatusOr<SourceEstimate> r = RefineEstimate(area, spots, told, nullptr);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GE(r->intensity_cps, 450.0);
  EXPECT_LE(r->intensity_cps, 550.0);
  // The counts are weighed against the background it is given: counts at that level show no
  // source.
  RunningEstimatorOptions louder;
  louder.background_cps = kBackground + 15.0;
  std::vector<Measurement> quiet;
  for (int x = 0; x < 5; ++x) quiet.push_back({{x, 0}, kBackground + 15.0, 1.0});
  const absl::StatusOr<SourceEstimate> none = RefineEstimate(area, quiet, louder, nullptr);
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_FALSE(none->has_signal);
  EXPECT_TRUE(RefineEstimate(area, quiet, {}, nullptr)->has_signal);  // Against 25 cps they do.
  EXPECT_FALSE(RefineEstimate(area, {}, {}, nullptr).ok());
}

}  // namespace
}  // namespace radsearch
