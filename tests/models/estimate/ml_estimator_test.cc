#include "models/estimate/ml_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "models/sim/radiation_field.h"
#include "models/sim/random.h"

namespace radsearch {
namespace {

// One 1 s measurement of the source at every free node of the area (a grid survey).
std::vector<Measurement> Survey(const Area& area, Point source, double intensity,
                                std::uint64_t seed) {
  const RadiationField field(area, source, intensity, 25.0);
  Rng rng = MakeRng(seed);
  std::vector<Measurement> out;
  for (Cell c : area.FreeCells()) {
    const double counts =
        static_cast<double>(std::poisson_distribution<std::int64_t>(field.Rate(c))(rng));
    out.push_back({c, counts, 1.0});
  }
  return out;
}

TEST(MlEstimatorTest, RecoversAKnownSource) {
  const Area area = Area::Empty(10, 10);
  const Point kSource{6.3, 4.6};
  const std::vector<Measurement> m = Survey(area, kSource, 2000.0, 11);
  absl::StatusOr<SourceEstimate> e = EstimateSource(area, m);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_TRUE(e->has_signal);
  EXPECT_NEAR(e->position.x, kSource.x, 0.15);
  EXPECT_NEAR(e->position.y, kSource.y, 0.15);
  EXPECT_NEAR(e->intensity_cps / 2000.0, 1.0, 0.1);
  EXPECT_GT(e->sigma_x, 0.0);
  EXPECT_LT(e->sigma_x, 0.2);
  EXPECT_LT(e->sigma_y, 0.2);
  EXPECT_GT(e->sigma_intensity, 0.0);
}

TEST(MlEstimatorTest, AWindowAroundTheSourceFindsTheSameFit) {
  const Area area = Area::Empty(10, 10);
  const Point kSource{6.3, 4.6};
  const std::vector<Measurement> m = Survey(area, kSource, 2000.0, 11);
  const SourceEstimate global = *EstimateSource(area, m);
  MlEstimatorOptions o;
  o.window_center = Cell{6, 5};
  o.window_radius = 2.0;
  const SourceEstimate local = *EstimateSource(area, m, o);
  EXPECT_NEAR(local.position.x, global.position.x, 1e-3);
  EXPECT_NEAR(local.position.y, global.position.y, 1e-3);
  EXPECT_NEAR(local.intensity_cps, global.intensity_cps, 1e-3 * global.intensity_cps);
  // A window away from the source keeps its fit near the window (the refinement starts at its
  // best grid point).
  o.window_center = Cell{1, 8};
  o.window_radius = 1.0;
  const SourceEstimate away = *EstimateSource(area, m, o);
  EXPECT_GT(std::hypot(away.position.x - kSource.x, away.position.y - kSource.y), 2.0);
}

TEST(MlEstimatorTest, ErrorsMatchTheirSigmasOverSeeds) {
  // Over repeated surveys the standardised errors should have a spread near 1.
  const Area area = Area::Empty(10, 10);
  const Point kSource{3.7, 5.2};
  double z2 = 0.0;
  constexpr int kRuns = 30;
  for (int i = 0; i < kRuns; ++i) {
    absl::StatusOr<SourceEstimate> e = EstimateSource(area, Survey(area, kSource, 500.0, 100 + i));
    ASSERT_TRUE(e.ok());
    const double z = (e->position.x - kSource.x) / e->sigma_x;
    z2 += z * z;
  }
  const double rms = std::sqrt(z2 / kRuns);
  EXPECT_GT(rms, 0.5);
  EXPECT_LT(rms, 2.0);
}

TEST(MlEstimatorTest, UsesOcclusionLikeThePhysics) {
  // Behind the wall the detector sees only background, which the estimator must explain
  // by the wall, not by a weak source: the estimate stays on the source's side.
  const Area area = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt");
  const Point kSource{7.2, 1.4};
  absl::StatusOr<SourceEstimate> e = EstimateSource(area, Survey(area, kSource, 3000.0, 5));
  ASSERT_TRUE(e.ok());
  EXPECT_TRUE(e->has_signal);
  EXPECT_NEAR(e->position.x, kSource.x, 0.2);
  EXPECT_NEAR(e->position.y, kSource.y, 0.2);
}

TEST(MlEstimatorTest, SaysSoWhenThereIsNoSignal) {
  const Area area = Area::Empty(10, 10);
  int false_alarms = 0;
  constexpr int kRuns = 40;
  for (int i = 0; i < kRuns; ++i) {
    absl::StatusOr<SourceEstimate> e = EstimateSource(area, Survey(area, {5, 5}, 0.0, 900 + i));
    ASSERT_TRUE(e.ok());
    false_alarms += e->has_signal ? 1 : 0;
  }
  EXPECT_LE(false_alarms, 1);
}

// Noise-free counts at (0, 0) and (1, 0) fit every point of a circle through the source
// exactly, each point with its own intensity; a known intensity range picks the arc.
std::vector<Measurement> TwoSpots(const Area& area, Point source, double intensity) {
  std::vector<Measurement> m;
  for (Cell c : {Cell{0, 0}, Cell{1, 0}}) {
    m.push_back({c, 25.0 + intensity * InverseSquareGain(area, c, source), 1.0});
  }
  return m;
}

TEST(MlEstimatorTest, AKnownIntensityRangePicksThePointOnTheCircle) {
  const Area area = Area::Empty(10, 10);
  const Point kSource{1.2, 0.9};
  const std::vector<Measurement> m = TwoSpots(area, kSource, 500.0);
  MlEstimatorOptions told;
  told.min_intensity_cps = 480.0;
  told.max_intensity_cps = 520.0;
  absl::StatusOr<SourceEstimate> e = EstimateSource(area, m, told);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_TRUE(e->has_signal);
  EXPECT_GE(e->intensity_cps, 480.0);
  EXPECT_LE(e->intensity_cps, 520.0);
  EXPECT_NEAR(e->position.x, kSource.x, 0.1);
  EXPECT_NEAR(e->position.y, kSource.y, 0.1);
  // Told a range the source is not in, the fit goes to the circle's point of that strength:
  // the two rates' ratio is still the source's, far from it.
  told.min_intensity_cps = 1500.0;
  told.max_intensity_cps = 1700.0;
  e = EstimateSource(area, m, told);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_GE(e->intensity_cps, 1500.0);
  EXPECT_LE(e->intensity_cps, 1700.0);
  const auto ratio = [&](Point p) {
    return InverseSquareGain(area, {1, 0}, p) / InverseSquareGain(area, {0, 0}, p);
  };
  EXPECT_NEAR(ratio(e->position), ratio(kSource), 0.02 * ratio(kSource));
  EXPECT_GT(std::sqrt(SquaredDistance(e->position, kSource)), 0.8);
}

TEST(MlEstimatorTest, RefusesEmptyOrBadInput) {
  const Area area = Area::Empty(10, 10);
  EXPECT_FALSE(EstimateSource(area, {}).ok());
  EXPECT_FALSE(EstimateSource(area, {{{20, 0}, 5, 1}}).ok());
  MlEstimatorOptions coarse;
  coarse.grid_spacing = 0.5;
  EXPECT_FALSE(EstimateSource(area, {{{0, 0}, 5, 1}}, coarse).ok());
  for (const auto& [lo, hi] :
       std::vector<std::pair<double, double>>{{-1.0, 100.0}, {100.0, 100.0}, {200.0, 100.0}}) {
    MlEstimatorOptions range;
    range.min_intensity_cps = lo;
    range.max_intensity_cps = hi;
    EXPECT_FALSE(EstimateSource(area, {{{0, 0}, 5, 1}}, range).ok()) << lo << " to " << hi;
  }
}

}  // namespace
}  // namespace radsearch
