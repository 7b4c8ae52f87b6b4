#include "models/sim/radiation_field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

// Random segments over random walls against a sampled reference: a sample well inside a wall
// square blocks; every sample well outside all of them is clear; the rare case between is
// skipped.
TEST(RadiationFieldTest, OcclusionMatchesASampledReferenceOnRandomWalls) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coord(-0.5, 19.5);
  int compared = 0;
  int blocked = 0;
  for (int layout = 0; layout < 20; ++layout) {
    std::vector<Cell> walls;
    for (int k = 0; k < 40; ++k) {
      walls.push_back({static_cast<int>(rng() % 20), static_cast<int>(rng() % 20)});
    }
    const Area area = *Area::FromWalls(20, 20, walls);
    for (int trial = 0; trial < 200; ++trial) {
      const Point a{coord(rng), coord(rng)};
      const Point b{coord(rng), coord(rng)};
      // The largest signed depth of a sample inside a wall square near it (negative: outside).
      double depth = -1.0;
      constexpr int kSamples = 20000;
      for (int i = 0; i <= kSamples; ++i) {
        const double t = static_cast<double>(i) / kSamples;
        const Point p{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
        const Cell n = NearestNode(p);
        for (int y = n.y - 1; y <= n.y + 1; ++y) {
          for (int x = n.x - 1; x <= n.x + 1; ++x) {
            if (!area.InBounds({x, y}) || !area.IsWall({x, y})) continue;
            depth = std::max(depth, std::min(0.5 - std::abs(p.x - x), 0.5 - std::abs(p.y - y)));
          }
        }
      }
      // The signed depth changes by at most the sample step (under 1.5e-3) between samples.
      if (std::abs(depth) < 1e-3) continue;
      ++compared;
      blocked += depth > 0.0 ? 1 : 0;
      ASSERT_EQ(SegmentBlocked(area, a, b), depth > 0.0)
          << "(" << a.x << ", " << a.y << ") -> (" << b.x << ", " << b.y << ")";
    }
  }
  EXPECT_GT(compared, 3900);
  EXPECT_GT(blocked, 1000);  // Both outcomes are exercised.
  EXPECT_LT(blocked, compared - 1000);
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
