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

TEST(MlEstimatorTest, RefusesEmptyOrBadInput) {
  const Area area = Area::Empty(10, 10);
  EXPECT_FALSE(EstimateSource(area, {}).ok());
  EXPECT_FALSE(EstimateSource(area, {{{20, 0}, 5, 1}}).ok());
  MlEstimatorOptions coarse;
  coarse.grid_spacing = 0.5;
  EXPECT_FALSE(EstimateSource(area, {{{0, 0}, 5, 1}}, coarse).ok());
}

}  // namespace
}  // namespace radsearch
