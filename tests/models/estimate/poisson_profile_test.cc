#include "models/estimate/poisson_profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace radsearch {
namespace {

constexpr double kBackground = 25.0;

// Totals whose rates are exactly b + mu * g: the profile must return mu.
TEST(PoissonProfileTest, RecoversTheIntensityOfNoiselessTotals) {
  const std::vector<double> gains = {1.0, 0.25, 0.04, 0.5};
  constexpr double kMu = 800.0;
  std::vector<NodeTotals> nodes;
  for (size_t j = 0; j < gains.size(); ++j) {
    nodes.push_back({{static_cast<int>(j), 0}, 2.0 * (kBackground + kMu * gains[j]), 2.0});
  }
  EXPECT_NEAR(BestIntensity(nodes, gains.data(), kBackground, 1e8), kMu, 1e-6);
  EXPECT_NEAR(BestIntensityFrom(nodes, gains.data(), kBackground, 1e8, 5.0, 1e-9), kMu, 1e-4);
  EXPECT_NEAR(BestIntensityFrom(nodes, gains.data(), kBackground, 1e8, 1e6, 1e-9), kMu, 1e-4);
}

TEST(PoissonProfileTest, NoExcessCountsGiveZeroIntensity) {
  const std::vector<double> gains = {1.0, 0.5};
  const std::vector<NodeTotals> nodes = {{{0, 0}, 20.0, 1.0}, {{1, 0}, 24.0, 1.0}};
  EXPECT_EQ(BestIntensity(nodes, gains.data(), kBackground, 1e8), 0.0);
}

TEST(PoissonProfileTest, TheMaximumIsAStationaryPointOfTheLikelihood) {
  const std::vector<double> gains = {1.0, 0.2, 0.1};
  const std::vector<NodeTotals> nodes = {
      {{0, 0}, 130.0, 1.0}, {{1, 0}, 41.0, 1.0}, {{2, 0}, 38.0, 1.0}};
  const double mu = BestIntensity(nodes, gains.data(), kBackground, 1e8);
  const double at = PoissonLogLikelihood(nodes, gains.data(), kBackground, mu);
  EXPECT_GT(at, PoissonLogLikelihood(nodes, gains.data(), kBackground, mu * 1.01));
  EXPECT_GT(at, PoissonLogLikelihood(nodes, gains.data(), kBackground, mu * 0.99));
  EXPECT_GT(IntensityInformation(nodes, gains.data(), kBackground, mu), 0.0);
}

TEST(PoissonProfileTest, IntensityIsCappedAtTheMaximum) {
  const std::vector<double> gains = {1e-6};
  const std::vector<NodeTotals> nodes = {{{0, 0}, 1e6, 1.0}};
  EXPECT_EQ(BestIntensity(nodes, gains.data(), kBackground, 1e8), 1e8);
}

}  // namespace
}  // namespace radsearch
