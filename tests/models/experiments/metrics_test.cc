#include "models/experiments/metrics.h"

#include <gtest/gtest.h>

namespace radsearch::experiments {
namespace {

std::vector<Measurement> Path(std::initializer_list<Cell> cells) {
  std::vector<Measurement> p;
  for (Cell c : cells) p.push_back({c, 30, 1});
  return p;
}

TEST(TrappedTimeTest, ShareOfMovesEndingInTheTrappedPart) {
  const auto lower = [](Cell c) { return c.y <= 4; };
  // Start at (0, 0) (not a move), then 4 moves of which 2 end with y <= 4.
  EXPECT_DOUBLE_EQ(TrappedTime(Path({{0, 0}, {0, 4}, {0, 5}, {0, 4}, {0, 5}}), lower), 0.5);
  EXPECT_DOUBLE_EQ(TrappedTime(Path({{0, 0}, {0, 1}, {0, 2}}), lower), 1.0);
  EXPECT_DOUBLE_EQ(TrappedTime(Path({{0, 9}, {0, 8}}), lower), 0.0);
  EXPECT_DOUBLE_EQ(TrappedTime(Path({{0, 0}}), lower), 0.0);
}

TEST(FailureRateTest, CountsSearchesThatDidNotFindTheSource) {
  EXPECT_DOUBLE_EQ(FailureRate({true, false, true, true}), 0.25);
  EXPECT_DOUBLE_EQ(FailureRate({}), 0.0);
  EXPECT_DOUBLE_EQ(FailureRate({false}), 1.0);
}

TEST(BootstrapMeanTest, ConstantDataHaveAZeroWidthInterval) {
  const Interval i = BootstrapMean({4, 4, 4, 4}, 0.95, 500, 1);
  EXPECT_DOUBLE_EQ(i.mean, 4);
  EXPECT_DOUBLE_EQ(i.lo, 4);
  EXPECT_DOUBLE_EQ(i.hi, 4);
}

TEST(BootstrapMeanTest, MatchesTheNormalIntervalOnKnownData) {
  // 0..99: mean 49.5, standard error of the mean 28.87 / sqrt(100) = 2.887, so the 95 %
  // interval is about 49.5 +- 5.66.
  std::vector<double> v;
  v.reserve(100);
  for (int i = 0; i < 100; ++i) v.push_back(i);
  const Interval i = BootstrapMean(v, 0.95, 4000, 7);
  EXPECT_DOUBLE_EQ(i.mean, 49.5);
  EXPECT_NEAR(i.hi - i.mean, 5.66, 0.6);
  EXPECT_NEAR(i.mean - i.lo, 5.66, 0.6);
  // Seeded: the same seed gives the same interval.
  const Interval again = BootstrapMean(v, 0.95, 4000, 7);
  EXPECT_EQ(i.lo, again.lo);
  EXPECT_EQ(i.hi, again.hi);
  // A wider level gives a wider interval.
  const Interval wide = BootstrapMean(v, 0.99, 4000, 7);
  EXPECT_LT(wide.lo, i.lo);
  EXPECT_GT(wide.hi, i.hi);
  EXPECT_EQ(BootstrapMean({}, 0.95, 10, 1).mean, 0.0);
}

}  // namespace
}  // namespace radsearch::experiments
