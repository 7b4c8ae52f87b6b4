#include "models/sim/scenarios.h"

#include <gtest/gtest.h>

#include <set>

#include "models/sim/shortest_paths.h"
#include "models/sim/site_layouts.h"

namespace radsearch {
namespace {

TEST(ScenariosTest, TrainingDistributionMatchesTheAuthorsRecipe) {
  const TrainingScenarios gen;
  std::set<int> lengths;
  double intensity_min = 1e9;
  double intensity_max = 0.0;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    const Scenario s = gen.Generate(seed);
    ASSERT_EQ(s.area.width(), 10);
    const int walls = s.area.num_walls();
    ASSERT_GE(walls, 4);
    ASSERT_LE(walls, 8);
    lengths.insert(walls);
    // The wall is one straight segment touching a border.
    const std::vector<Cell> w = s.area.Walls();
    bool touches = false;
    for (Cell c : w) touches |= c.x == 0 || c.y == 0 || c.x == 9 || c.y == 9;
    EXPECT_TRUE(touches);
    const bool vertical = w.front().x == w.back().x;
    const int offset = vertical ? w.front().x : w.front().y;
    EXPECT_GE(offset, 3);
    EXPECT_LE(offset, 6);
    EXPECT_TRUE(s.area.IsFree(s.spec.start));
    EXPECT_TRUE(s.area.IsFree(NearestNode(s.spec.source)));
    EXPECT_NE(NearestNode(s.spec.source), s.spec.start);
    EXPECT_TRUE(ValidateEpisode(s.area, s.spec).ok());
    intensity_min = std::min(intensity_min, s.spec.intensity_cps);
    intensity_max = std::max(intensity_max, s.spec.intensity_cps);
  }
  EXPECT_EQ(lengths, (std::set<int>{4, 5, 6, 7, 8}));
  EXPECT_GE(intensity_min, 3000.0);
  EXPECT_LT(intensity_max, 7000.0);
  EXPECT_LT(intensity_min, 3100.0);
  EXPECT_GT(intensity_max, 6900.0);
}

TEST(ScenariosTest, GenerateIsAPureFunctionOfTheSeed) {
  const TrainingScenarios gen;
  const Scenario a = gen.Generate(7);
  const Scenario b = gen.Generate(7);
  EXPECT_EQ(a.area, b.area);
  EXPECT_EQ(a.spec.source.x, b.spec.source.x);
  EXPECT_EQ(a.spec.start, b.spec.start);
  EXPECT_EQ(a.spec.seed, b.spec.seed);
}

TEST(ScenariosTest, TestProtocolDrawsSourcesOverTheFreeArea) {
  const Area area = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt");
  const TestScenarios gen(area, {0, 0}, 500.0);
  std::set<int> nodes;
  for (std::uint64_t seed = 0; seed < 3000; ++seed) {
    const Scenario s = gen.Generate(seed);
    EXPECT_EQ(s.spec.start, (Cell{0, 0}));
    EXPECT_EQ(s.spec.intensity_cps, 500.0);
    const Cell n = NearestNode(s.spec.source);
    EXPECT_TRUE(area.IsFree(n));
    EXPECT_NE(n, (Cell{0, 0}));
    nodes.insert(area.Index(n));
  }
  EXPECT_EQ(nodes.size(), 100u - 6u - 1u);  // Every free node but the start.
}

TEST(ScenariosTest, RadA2cScenesDrawTheirAreasStrengthsBackgroundsAndStarts) {
  const RadA2cScenes scenes;
  std::set<int> wall_counts;
  double lo_i = 1e9, hi_i = 0, lo_b = 1e9, hi_b = 0;
  for (int i = 0; i < 300; ++i) {
    const Scenario sc = scenes.Generate(DeriveSeed(5, static_cast<std::uint64_t>(i)));
    EXPECT_EQ(sc.area.width(), 20);
    EXPECT_EQ(sc.area.height(), 20);
    wall_counts.insert(sc.area.num_walls());
    ASSERT_TRUE(sc.background_cps.has_value());
    lo_b = std::min(lo_b, *sc.background_cps);
    hi_b = std::max(hi_b, *sc.background_cps);
    lo_i = std::min(lo_i, sc.spec.intensity_cps);
    hi_i = std::max(hi_i, sc.spec.intensity_cps);
    EXPECT_TRUE(sc.area.IsFree(sc.spec.start));
    EXPECT_TRUE(sc.area.IsFree(NearestNode(sc.spec.source)));
    EXPECT_GE(std::sqrt(SquaredDistance(CenterOf(sc.spec.start), sc.spec.source)), 10.0);
    EXPECT_GE(ShortestPaths(sc.area, NearestNode(sc.spec.source)).Distance(sc.spec.start), 10);
  }
  EXPECT_TRUE(wall_counts.count(0));   // Some scenes have no obstacle ...
  EXPECT_GT(wall_counts.size(), 20u);  // ... and the others many layouts.
  EXPECT_GE(lo_i, 1e5);
  EXPECT_LE(hi_i, 1e6);
  EXPECT_LT(lo_i, 1.3e5);
  EXPECT_GT(hi_i, 0.8e6);
  EXPECT_GE(lo_b, 10.0);
  EXPECT_LE(hi_b, 51.0);
  EXPECT_LT(lo_b, 13.0);
  EXPECT_GT(hi_b, 48.0);
  const Scenario a = scenes.Generate(42);
  const Scenario b = scenes.Generate(42);
  EXPECT_EQ(a.area, b.area);
  EXPECT_EQ(a.spec.start, b.spec.start);
  EXPECT_EQ(*a.background_cps, *b.background_cps);
}

}  // namespace
}  // namespace radsearch
