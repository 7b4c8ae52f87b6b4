#include "models/sim/radiation_field.h"

#include <gtest/gtest.h>

namespace radsearch {
namespace {

Area WithWalls(const std::vector<Cell>& walls) { return *Area::FromWalls(10, 10, walls); }

TEST(RadiationFieldTest, InverseSquareLawWithBackground) {
  const RadiationField f(Area::Empty(10, 10), {3.0, 4.0}, 1000.0, 25.0);
  EXPECT_DOUBLE_EQ(f.Rate({0, 0}), 25.0 + 1000.0 / 25.0);
  EXPECT_DOUBLE_EQ(f.Rate({3, 2}), 25.0 + 1000.0 / 4.0);
}

TEST(RadiationFieldTest, SquaredDistanceIsFlooredAtOneHundredthSquareMetre) {
  const RadiationField f(Area::Empty(10, 10), {3.0, 4.0}, 1000.0, 25.0);
  EXPECT_DOUBLE_EQ(f.Rate({3, 4}), 25.0 + 1000.0 / kMinSquaredDistance);
  const RadiationField g(Area::Empty(10, 10), {3.05, 4.0}, 1000.0, 25.0);
  EXPECT_DOUBLE_EQ(g.Rate({3, 4}), 25.0 + 1000.0 / 0.01);
}

struct OcclusionCase {
  const char* name;
  std::vector<Cell> walls;
  Point from;
  Point to;
  bool blocked;
};

TEST(RadiationFieldTest, OcclusionIsExact) {
  const OcclusionCase kCases[] = {
      {"straight through a wall", {{5, 0}}, {4, 0}, {6, 0}, true},
      {"clear line", {{5, 0}}, {4, 1}, {6, 1}, false},
      {"along a wall's top edge", {{5, 0}}, {4, 0.5}, {6, 0.5}, false},
      {"along a wall's side edge", {{5, 5}}, {4.5, 2}, {4.5, 8}, false},
      {"diagonal through centre", {{5, 5}}, {4, 4}, {6, 6}, true},
      {"grazing corner only", {{5, 5}}, {4, 5}, {5, 6}, false},
      {"just inside the corner", {{5, 5}}, {4, 5}, {5.01, 6}, true},
      {"behind two walls", {{3, 0}, {6, 0}}, {0, 0}, {8.2, 0.1}, true},
      {"end point on a wall edge", {{5, 5}}, {2, 5}, {4.5, 5}, false},
      {"source just past the edge", {{5, 5}}, {2, 5}, {4.51, 5}, true},
  };
  for (const OcclusionCase& c : kCases) {
    EXPECT_EQ(SegmentBlocked(WithWalls(c.walls), c.from, c.to), c.blocked) << c.name;
    EXPECT_EQ(SegmentBlocked(WithWalls(c.walls), c.to, c.from), c.blocked) << c.name << " reversed";
  }
}

TEST(RadiationFieldTest, BlockedDetectorSeesBackgroundOnly) {
  const Area a = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt");
  const RadiationField f(a, {8.2, 1.3}, 5000.0, 25.0);
  EXPECT_DOUBLE_EQ(f.Rate({1, 1}), 25.0);
  EXPECT_GT(f.Rate({8, 8}), 25.0);
  EXPECT_GT(f.Rate({5, 9}), 25.0);
  EXPECT_DOUBLE_EQ(InverseSquareGain(a, {1, 1}, {8.2, 1.3}), 0.0);
}

}  // namespace
}  // namespace radsearch
