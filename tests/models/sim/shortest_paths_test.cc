#include "models/sim/shortest_paths.h"

#include <gtest/gtest.h>

namespace radsearch {
namespace {

TEST(ShortestPathsTest, ManhattanOnEmptyArea) {
  const Area a = Area::Empty(10, 10);
  const ShortestPaths p(a, {7, 3});
  for (Cell c : a.FreeCells()) EXPECT_EQ(p.Distance(c), ManhattanDistance(c, {7, 3}));
  EXPECT_EQ(p.Distance({-1, 0}), ShortestPaths::kUnreachable);
}

TEST(ShortestPathsTest, GoesAroundWalls) {
  // Wall x = 5, y = 0..5 (the one-wall area): from (4, 0) to (6, 0) goes over y = 6.
  const Area a = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt");
  const ShortestPaths p(a, {6, 0});
  EXPECT_EQ(p.Distance({4, 0}), 6 + 2 + 6);
  EXPECT_EQ(p.Distance({5, 0}), ShortestPaths::kUnreachable);
  const std::vector<Cell> path = p.PathFrom({4, 0});
  ASSERT_EQ(path.size(), 15u);
  for (size_t i = 1; i < path.size(); ++i) {
    EXPECT_EQ(ManhattanDistance(path[i - 1], path[i]), 1);
    EXPECT_TRUE(a.IsFree(path[i]));
  }
  EXPECT_EQ(path.back(), (Cell{6, 0}));
}

TEST(ShortestPathsTest, CutOffNodesAreUnreachable) {
  const Area a = *Area::FromLayoutText("...\n###\n...\n");
  const ShortestPaths p(a, {0, 0});
  EXPECT_EQ(p.Distance({2, 0}), 2);
  EXPECT_EQ(p.Distance({0, 2}), ShortestPaths::kUnreachable);
  EXPECT_FALSE(p.StepToward({0, 2}).has_value());
  EXPECT_FALSE(p.StepToward({0, 0}).has_value());
  EXPECT_TRUE(p.PathFrom({0, 2}).empty());
}

TEST(ShortestPathsTest, WallTargetReachesNothing) {
  const Area a = *Area::FromLayoutText("..\n.#\n");
  const ShortestPaths p(a, {1, 0});
  EXPECT_EQ(p.Distance({0, 0}), ShortestPaths::kUnreachable);
}

}  // namespace
}  // namespace radsearch
