#include "models/sim/area.h"

#include <gtest/gtest.h>

#include <string>

namespace radsearch {
namespace {

constexpr char kOneWall[] = RADSEARCH_LAYOUT_DIR "/one-wall.txt";

TEST(AreaTest, ParsesLayoutWithTopRowFirst) {
  absl::StatusOr<Area> a = Area::FromLayoutText("..#\n...\n#..\n");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->width(), 3);
  EXPECT_EQ(a->height(), 3);
  EXPECT_TRUE(a->IsWall({0, 0}));
  EXPECT_TRUE(a->IsWall({2, 2}));
  EXPECT_TRUE(a->IsFree({1, 1}));
  EXPECT_FALSE(a->IsFree({3, 0}));
  EXPECT_FALSE(a->IsWall({-1, 0}));
  EXPECT_EQ(a->num_walls(), 2);
  EXPECT_EQ(a->ToLayoutText(), "..#\n...\n#..\n");
}

TEST(AreaTest, AcceptsCrLfAndTrailingBlankLines) {
  absl::StatusOr<Area> a = Area::FromLayoutText("..\r\n.#\r\n\r\n\n");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->height(), 2);
  EXPECT_TRUE(a->IsWall({1, 0}));
}

TEST(AreaTest, ShippedOneWallLayout) {
  absl::StatusOr<Area> a = Area::FromLayoutFile(kOneWall);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->width(), 10);
  EXPECT_EQ(a->height(), 10);
  EXPECT_EQ(a->num_walls(), 6);
  for (int y = 0; y < 6; ++y) EXPECT_TRUE(a->IsWall({5, y})) << y;
  EXPECT_TRUE(a->IsFree({5, 6}));
}

TEST(AreaTest, BadLayoutsNameLineAndColumn) {
  struct Case {
    std::string text;
    std::string want;
  };
  const Case kCases[] = {
      {"...\n..\n...\n", "line 2, column 3"},
      {"...\n.x.\n...\n", "line 2, column 2: unknown character 'x'"},
      {"##\n##\n", "no free node"},
      {"", "empty"},
      {".\n.\n", "too small"},
      {std::string(65, '.') + "\n" + std::string(65, '.') + "\n", "too large"},
  };
  for (const Case& c : kCases) {
    absl::StatusOr<Area> a = Area::FromLayoutText(c.text);
    ASSERT_FALSE(a.ok()) << c.text;
    EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(a.status().message().find(c.want), std::string::npos) << a.status();
  }
}

TEST(AreaTest, MissingFileIsNotFound) {
  absl::StatusOr<Area> a = Area::FromLayoutFile("/nonexistent/layout.txt");
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), absl::StatusCode::kNotFound);
}

TEST(AreaTest, FromWallsChecksSizeAndBounds) {
  EXPECT_FALSE(Area::FromWalls(1, 10, {}).ok());
  EXPECT_FALSE(Area::FromWalls(10, 65, {}).ok());
  EXPECT_FALSE(Area::FromWalls(4, 4, {{4, 0}}).ok());
  EXPECT_TRUE(Area::FromWalls(64, 64, {{63, 63}}).ok());
  absl::StatusOr<Area> a = Area::FromWalls(3, 2, {{1, 1}, {1, 1}});
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->num_walls(), 1);
  EXPECT_EQ(a->FreeCells().size(), 5u);
}

TEST(AreaTest, HashDependsOnWallsAndSize) {
  const Area a = Area::Empty(10, 10);
  EXPECT_EQ(a.Hash(), Area::Empty(10, 10).Hash());
  EXPECT_NE(a.Hash(), Area::Empty(10, 11).Hash());
  EXPECT_NE(a.Hash(), Area::FromWalls(10, 10, {{2, 2}})->Hash());
  EXPECT_EQ(a.Hash().size(), 16u);
  // Models in existing stores are tagged with these values: they must never change.
  EXPECT_EQ(a.Hash(), "e75aa6a3f96e8c23");
}

TEST(AreaTest, ContainsCoversNodeSquares) {
  const Area a = Area::Empty(10, 10);
  EXPECT_TRUE(a.Contains({-0.3, 4.0}));
  EXPECT_TRUE(a.Contains({-0.5, -0.5}));
  EXPECT_FALSE(a.Contains({9.5, 0.0}));
  EXPECT_FALSE(a.Contains({0.0, -0.51}));
}

}  // namespace
}  // namespace radsearch
