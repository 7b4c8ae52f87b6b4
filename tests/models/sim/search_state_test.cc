#include "models/sim/search_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace radsearch {
namespace {

class SearchStateTest : public ::testing::Test {
 protected:
  Area area_ = *Area::FromLayoutText("...\n.#.\n...\n");
};

TEST_F(SearchStateTest, PlanesArePaddedWithWalls) {
  SearchState s(area_);
  ASSERT_TRUE(s.Observe({{0, 0}, 10, 1}).ok());
  EXPECT_EQ(s.plane_width(), 5);
  EXPECT_EQ(s.plane_height(), 5);
  std::vector<float> in(3 * s.plane_size());
  s.WriteNetworkInput(in.data());
  auto map = [&](int x, int y) { return in[(y + 1) * 5 + (x + 1)]; };
  EXPECT_EQ(map(-1, -1), SearchState::kWallValue);
  EXPECT_EQ(map(3, 1), SearchState::kWallValue);
  EXPECT_EQ(map(1, 1), SearchState::kWallValue);
  EXPECT_EQ(map(2, 2), SearchState::kFreeValue);
  EXPECT_EQ(map(0, 0), SearchState::kDetectorValue);
}

TEST_F(SearchStateTest, MeanIsCountsPerSecondAcrossDwells) {
  SearchState s(area_);
  ASSERT_TRUE(s.Observe({{0, 0}, 30, 1.0}).ok());
  ASSERT_TRUE(s.Observe({{0, 0}, 90, 2.0}).ok());  // 120 counts in 3 s.
  EXPECT_DOUBLE_EQ(s.MeanRate({0, 0}), 40.0);
  EXPECT_EQ(s.MeasurementCount({0, 0}), 2);
  EXPECT_EQ(s.steps(), 1);
  ASSERT_TRUE(s.Observe({{1, 0}, 20, 0.5}).ok());
  EXPECT_DOUBLE_EQ(s.MeanRate({1, 0}), 40.0);
  EXPECT_DOUBLE_EQ(s.MaxMeanRate(), 40.0);
  EXPECT_EQ(s.position(), (Cell{1, 0}));
}

TEST_F(SearchStateTest, NetworkInputNormalisesEachMeasurementPlane) {
  SearchState s(area_);
  ASSERT_TRUE(s.Observe({{0, 0}, 50, 1}).ok());
  ASSERT_TRUE(s.Observe({{1, 0}, 100, 1}).ok());
  ASSERT_TRUE(s.Observe({{0, 0}, 50, 1}).ok());
  std::vector<float> in(3 * s.plane_size());
  s.WriteNetworkInput(in.data());
  const int ps = s.plane_size();
  auto at = [&](int plane, int x, int y) { return in[plane * ps + (y + 1) * 5 + (x + 1)]; };
  EXPECT_FLOAT_EQ(at(1, 0, 0), 0.5f);
  EXPECT_FLOAT_EQ(at(1, 1, 0), 1.0f);
  EXPECT_FLOAT_EQ(at(1, 2, 2), 0.0f);
  EXPECT_FLOAT_EQ(at(2, 0, 0), 1.0f);
  EXPECT_FLOAT_EQ(at(2, 1, 0), 0.5f);
  EXPECT_FLOAT_EQ(at(0, 0, 0), SearchState::kDetectorValue);
  EXPECT_FLOAT_EQ(at(0, 1, 0), SearchState::kFreeValue);
}

TEST_F(SearchStateTest, TheFourthPlaneIsTheLogRateAndLeavesTheOthersAlone) {
  SearchState s(area_);
  ASSERT_TRUE(s.Observe({{0, 0}, 50, 1}).ok());
  ASSERT_TRUE(s.Observe({{1, 0}, 3000, 2}).ok());
  const int ps = s.plane_size();
  std::vector<float> three(3 * ps);
  std::vector<float> four(4 * ps, -1.0f);  // stale values must be overwritten
  s.WriteNetworkInput(three.data());
  s.WriteNetworkInput(four.data(), s.plane_width(), s.plane_height(), SearchState::kLogRatePlanes);
  EXPECT_TRUE(std::equal(three.begin(), three.end(), four.begin()));
  auto at = [&](int x, int y) { return four[3 * ps + (y + 1) * 5 + (x + 1)]; };
  const double top = std::log1p(SearchState::kLogRateTop);
  EXPECT_FLOAT_EQ(at(0, 0), static_cast<float>(std::log1p(50.0) / top));
  EXPECT_FLOAT_EQ(at(1, 0), static_cast<float>(std::log1p(1500.0) / top));  // counts / dwell
  EXPECT_FLOAT_EQ(at(2, 2), 0.0f);                                          // unvisited
  EXPECT_FLOAT_EQ(four[3 * ps], 0.0f);                                      // border
}

TEST_F(SearchStateTest, MaxFollowsAFallingMean) {
  SearchState s(area_);
  ASSERT_TRUE(s.Observe({{0, 0}, 100, 1}).ok());
  ASSERT_TRUE(s.Observe({{1, 0}, 50, 1}).ok());
  ASSERT_TRUE(s.Observe({{0, 0}, 0, 1}).ok());  // Mean at (0,0) drops to 50.
  EXPECT_DOUBLE_EQ(s.MaxMeanRate(), 50.0);
}

TEST_F(SearchStateTest, RefusesBadMeasurementsAndChangesNothing) {
  SearchState s(area_);
  ASSERT_TRUE(s.Observe({{0, 0}, 10, 1}).ok());
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const Measurement kBad[] = {
      {{5, 0}, 10, 1},    {{1, 1}, 10, 1}, {{2, 0}, 10, 1},   {{0, 1}, -1, 1},
      {{0, 1}, kNaN, 1},  {{0, 1}, 10, 0}, {{0, 1}, 10, -1},  {{0, 1}, 1e12, 1},
      {{0, 1}, 10, kNaN}, {{1, 1}, 0, 1},  {{0, 1}, 10, 1e6},
  };
  for (const Measurement& m : kBad) {
    const absl::Status st = s.Observe(m);
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument)
        << m.position.x << "," << m.position.y << " " << m.counts << " " << m.dwell_seconds;
  }
  EXPECT_EQ(s.steps(), 0);
  EXPECT_EQ(s.history().size(), 1u);
  EXPECT_TRUE(s.Observe({{0, 0}, 10, 1}).ok());  // A failed move: same node.
  EXPECT_TRUE(s.Observe({{0, 1}, 10, 1}).ok());
}

TEST_F(SearchStateTest, ADwellJustOverTheLimitIsNamedAsSent) {
  SearchState s(area_);
  const absl::Status st = s.Observe({{0, 0}, 10, 3600.0001});
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("got 3600.0001"), std::string::npos) << st;
  EXPECT_EQ(s.Observe({{0, 0}, 10, 3600.0000001}).message(),
            "dwell must be in (0, 3600] seconds, got 3600.0000001");
  EXPECT_TRUE(s.Observe({{0, 0}, 10, 3600}).ok());
}

TEST(CheckBackgroundTest, AFaintOrDenormalBackgroundIsRefused) {
  EXPECT_TRUE(CheckBackground(25.0).ok());
  EXPECT_TRUE(CheckBackground(kMinBackgroundCps).ok());
  EXPECT_EQ(CheckBackground(1e-310, "background_cps").message(),
            "background_cps must be in 0.001..1e+09 cps, got 1e-310");
  EXPECT_FALSE(CheckBackground(0.0).ok());
  EXPECT_FALSE(CheckBackground(2e9).ok());
  EXPECT_FALSE(CheckBackground(std::nan("")).ok());
}

}  // namespace
}  // namespace radsearch

namespace radsearch {
namespace {

TEST(SearchStatePaddingTest, SmallAreaLooksWalledInsideALargerInput) {
  const Area area = Area::Empty(3, 2);
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{2, 1}, 30, 1}).ok());
  constexpr int kW = 7;
  constexpr int kH = 6;
  std::vector<float> in(3 * kW * kH, -1.0f);
  s.WriteNetworkInput(in.data(), kW, kH);
  auto map = [&](int px, int py) { return in[py * kW + px]; };
  EXPECT_EQ(map(1, 1), SearchState::kFreeValue);      // Node (0, 0).
  EXPECT_EQ(map(3, 2), SearchState::kDetectorValue);  // Node (2, 1).
  EXPECT_EQ(map(4, 1), SearchState::kWallValue);      // Beyond the area: wall.
  EXPECT_EQ(map(1, 3), SearchState::kWallValue);
  EXPECT_EQ(map(6, 5), SearchState::kWallValue);
  EXPECT_FLOAT_EQ(in[kW * kH + 2 * kW + 3], 1.0f);  // Mean plane at the detector.
  EXPECT_FLOAT_EQ(in[kW * kH + 5 * kW + 6], 0.0f);
}

TEST(SearchStatePaddingTest, ResetForgetsEverything) {
  SearchState s(Area::Empty(4, 4));
  ASSERT_TRUE(s.Observe({{1, 1}, 30, 1}).ok());
  s.Reset(Area::Empty(5, 5));
  EXPECT_FALSE(s.started());
  EXPECT_EQ(s.area().width(), 5);
  EXPECT_EQ(s.MeanRate({1, 1}), 0.0);
  EXPECT_EQ(s.MaxMeanRate(), 0.0);
  EXPECT_TRUE(s.Observe({{4, 4}, 3, 1}).ok());
}

}  // namespace
}  // namespace radsearch
