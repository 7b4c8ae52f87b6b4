#include "models/estimate/source_plane.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "models/sim/radiation_field.h"

namespace radsearch {
namespace {

// Noise-free counts of a source at (6.1, 6.9) on background 25, its intensity a level of
// the plane's grid (10^3.4, about 2,500 cps).
Measurement At(const Area& area, Cell c) {
  const SourcePosteriorOptions o = SourcePlane::PosteriorOptions();
  const double intensity =
      std::exp(std::log(o.min_intensity_cps) +
               std::log(o.max_intensity_cps / o.min_intensity_cps) * 9 / (o.intensity_levels - 1));
  const double rate = 25.0 + intensity * InverseSquareGain(area, c, {6.1, 6.9});
  return {c, rate, 1.0};
}

TEST(SourcePlaneTest, PeaksAtTheSourceNodeAndIsZeroAtWalls) {
  const Area area = *Area::FromWalls(10, 10, {{0, 5}, {1, 5}, {2, 5}, {3, 5}});
  SearchState state(area);
  SourcePlane plane;
  plane.Reset(area, 25.0);
  ASSERT_TRUE(state.Observe(At(area, {0, 0})).ok());
  for (int x = 1; x <= 8; ++x) ASSERT_TRUE(state.Observe(At(area, {x, 0})).ok());
  for (int y = 1; y <= 9; ++y) ASSERT_TRUE(state.Observe(At(area, {8, y})).ok());
  plane.CatchUp(state);
  EXPECT_EQ(plane.observed(), state.history().size());
  const std::vector<std::uint8_t>& v = plane.Values();
  ASSERT_EQ(v.size(), static_cast<size_t>(area.num_nodes()));
  const int peak = static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
  EXPECT_EQ(area.CellAt(peak), (Cell{6, 7}));
  // Nodes far from the source hold (next to) nothing.
  EXPECT_LE(v[area.Index({1, 8})], 5);
  EXPECT_LE(v[area.Index({3, 1})], 5);
  EXPECT_EQ(v[peak], 255);
  for (int i = 0; i < area.num_nodes(); ++i) {
    if (area.IsWall(area.CellAt(i))) {
      EXPECT_EQ(v[i], 0) << i;
    }
  }
}

TEST(SourcePlaneTest, OneBackgroundMeasurementClearsItsSurroundings) {
  const Area area = Area::Empty(6, 6);
  SearchState state(area);
  SourcePlane plane;
  plane.Reset(area, 25.0);
  ASSERT_TRUE(state.Observe({{0, 0}, 25.0, 1.0}).ok());
  plane.CatchUp(state);
  // One background-level measurement: a source there would have shown, one far away
  // might not.
  const std::vector<std::uint8_t> first = plane.Values();
  EXPECT_EQ(first[area.Index({5, 5})], 255);
  EXPECT_LT(first[area.Index({0, 0})], first[area.Index({2, 2})]);
  EXPECT_LT(first[area.Index({2, 2})], first[area.Index({5, 5})]);
  // Catching up twice with the same state changes nothing; a new measurement does.
  plane.CatchUp(state);
  EXPECT_EQ(plane.Values(), first);
  ASSERT_TRUE(state.Observe({{1, 0}, 400.0, 1.0}).ok());
  plane.CatchUp(state);
  EXPECT_EQ(plane.observed(), 2u);
  EXPECT_NE(plane.Values(), first);
}

TEST(SourcePlaneTest, ReadsCountsAgainstItsBackground) {
  // 100 cps over 10 s: at a 100 cps background nothing is near; at 25 cps it is a source
  // of 75 cps net, and a weak one next to the detector fits it as well as a strong one
  // far away.
  const Area area = Area::Empty(6, 6);
  SearchState state(area);
  ASSERT_TRUE(state.Observe({{0, 0}, 1000.0, 10.0}).ok());
  auto values = [&](double background_cps) {
    SourcePlane plane;
    plane.Reset(area, background_cps);
    plane.CatchUp(state);
    return plane.Values();
  };
  const std::vector<std::uint8_t> at_100 = values(100.0);
  const std::vector<std::uint8_t> at_25 = values(25.0);
  EXPECT_EQ(at_100[area.Index({5, 5})], 255);
  EXPECT_LT(at_100[area.Index({1, 0})], at_100[area.Index({5, 5})] / 4);
  EXPECT_GT(at_25[area.Index({1, 0})], at_25[area.Index({5, 5})]);
}

TEST(SourcePlaneTest, LearnsABackgroundToldOnlyRoughly) {
  // Twelve measurements of 25 cps, along the bottom to (5, 0) and up to (5, 6), told 18 cps. Taken
  // as known, the excess is a source next to the walk; told 18 to within about 20 %, the plane
  // learns the background and is near the one told the right figure.
  const Area area = Area::Empty(10, 10);
  SearchState state(area);
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(state.Observe({i < 6 ? Cell{i, 0} : Cell{5, i - 5}, 25.0, 1.0}).ok());
  }
  auto plane = [&](double told, double uncertainty) {
    auto p = std::make_unique<SourcePlane>();
    p->Reset(area, told, uncertainty);
    p->CatchUp(state);
    return p;
  };
  const auto known = plane(18.0, 0.0);
  const auto rough = plane(18.0, 0.2);
  const auto right = plane(25.0, 0.0);
  EXPECT_FALSE(known->LearnsBackground());
  EXPECT_TRUE(rough->LearnsBackground());
  EXPECT_EQ(known->BackgroundMean(), 18.0);
  EXPECT_NEAR(rough->BackgroundMean(), 25.0, 2.5);
  auto distance = [](const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
    int sum = 0;
    for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int{a[i]} - int{b[i]});
    return sum;
  };
  const std::vector<std::uint8_t>& to_right = right->Values();
  EXPECT_LT(distance(rough->Values(), to_right), distance(known->Values(), to_right) / 4);
  // Taken as known, the excess is a source beside the walk, and the far corner, from where no
  // source lifts every node of the walk alike by 7 cps, is nearly ruled out.
  EXPECT_LT(2 * known->Values()[area.Index({9, 9})], rough->Values()[area.Index({9, 9})]);
}

TEST(SourcePlaneTest, WritesPlanesWhereTheStateWritesItsOwn) {
  const Area area = Area::Empty(3, 2);
  SearchState state(area);
  ASSERT_TRUE(state.Observe({{1, 1}, 30.0, 1.0}).ok());
  std::vector<std::uint8_t> values(area.num_nodes());
  for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<std::uint8_t>(40 * (i + 1));
  const NetworkInputShape shape{6, 5, SourcePlane::kPlanes};
  std::vector<float> in(shape.size(), -1.0f);
  WriteNetworkInput(state, values.data(), shape, in.data());
  // The first four planes are the state's own.
  std::vector<float> four(6 * 5 * SearchState::kLogRatePlanes);
  state.WriteNetworkInput(four.data(), 6, 5, SearchState::kLogRatePlanes);
  EXPECT_TRUE(std::equal(four.begin(), four.end(), in.begin()));
  const float* source = in.data() + four.size();
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 6; ++x) {
      const bool inside = x >= 1 && x <= 3 && y >= 1 && y <= 2;
      const float want = inside ? values[area.Index({x - 1, y - 1})] / 255.0f : 0.0f;
      EXPECT_FLOAT_EQ(source[y * 6 + x], want) << x << "," << y;
    }
  }
  // Without values the plane is zero; other plane counts are the state's alone.
  WriteNetworkInput(state, nullptr, shape, in.data());
  EXPECT_TRUE(std::all_of(in.begin() + four.size(), in.end(), [](float f) { return f == 0.0f; }));
  std::vector<float> three(6 * 5 * 3), direct(6 * 5 * 3);
  WriteNetworkInput(state, values.data(), {6, 5, 3}, three.data());
  state.WriteNetworkInput(direct.data(), 6, 5, 3);
  EXPECT_EQ(three, direct);
}

TEST(SourcePlaneTest, SupportedPlaneCounts) {
  EXPECT_TRUE(NetworkPlanesSupported(3));
  EXPECT_TRUE(NetworkPlanesSupported(4));
  EXPECT_TRUE(NetworkPlanesSupported(5));
  EXPECT_FALSE(NetworkPlanesSupported(2));
  EXPECT_FALSE(NetworkPlanesSupported(6));
}

}  // namespace
}  // namespace radsearch
