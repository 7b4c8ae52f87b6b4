#include "models/policy/detector_window.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace radsearch {
namespace {

constexpr int kSide = 8;
constexpr int kCell = 2;

float At(const std::vector<float>& planes, int plane, int i, int j) {
  return planes[static_cast<size_t>(plane * kSide * kSide + j * kSide + i)];
}

std::vector<float> Write(const SearchState& s, const std::vector<double>& mass, double b = 25.0) {
  std::vector<float> out(static_cast<size_t>(DetectorWindow::kPlanes * kSide * kSide), -1.0f);
  DetectorWindow::Write(s, mass, b, kSide, kCell, out.data());
  return out;
}

TEST(DetectorWindowTest, FinePlanesShowTheNodesAroundTheDetector) {
  const Area area = *Area::FromWalls(4, 4, {{2, 1}});
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{1, 1}, 25, 1}).ok());
  ASSERT_TRUE(s.Observe({{1, 2}, 25 + 25 * 9, 1}).ok());  // net = 9 b
  ASSERT_TRUE(s.Observe({{1, 1}, 25, 1}).ok());
  std::vector<double> mass(16, 0.0);
  mass[static_cast<size_t>(area.Index({0, 0}))] = 0.5;
  mass[static_cast<size_t>(area.Index({3, 3}))] = 2.0;
  const std::vector<float> w = Write(s, mass);
  const int c = kSide / 2;  // The detector at (1, 1).
  EXPECT_EQ(At(w, 0, c, c), 0.0f);
  EXPECT_EQ(At(w, 0, c + 1, c), 1.0f);      // The wall at (2, 1).
  EXPECT_EQ(At(w, 0, c - 2, c), 1.0f);      // Off the area.
  EXPECT_EQ(At(w, 0, c + 2, c + 2), 0.0f);  // (3, 3).
  EXPECT_EQ(At(w, 1, c, c), 0.5f);          // Two of at most four measurements.
  EXPECT_EQ(At(w, 1, c, c + 1), 0.25f);
  EXPECT_EQ(At(w, 2, c, c), 0.0f);  // Background only.
  EXPECT_NEAR(At(w, 2, c, c + 1), std::log(10.0) / std::log1p(DetectorWindow::kSignalTop), 1e-6);
  EXPECT_FLOAT_EQ(At(w, 3, c + 2, c + 2), 1.0f);  // The largest node mass.
  EXPECT_FLOAT_EQ(At(w, 3, c - 1, c - 1), 0.5f);  // sqrt(0.5 / 2).
  EXPECT_EQ(At(w, 3, c, c), 0.0f);
}

TEST(DetectorWindowTest, CoarsePlanesSummariseCellsAndFoldTheFarArea) {
  const Area area = Area::Empty(40, 3);
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{0, 1}, 25, 1}).ok());
  std::vector<double> mass(static_cast<size_t>(area.num_nodes()), 0.0);
  mass[static_cast<size_t>(area.Index({39, 1}))] = 1.0;  // Far beyond the window.
  const std::vector<float> w = Write(s, mass);
  const int c = kSide / 2;
  // Cell c covers offsets -1..0: x = 0 (x = -1 is off the area); rows y = 0 and 1.
  EXPECT_FLOAT_EQ(At(w, 4, c, c), 2.0f / 4.0f);
  EXPECT_FLOAT_EQ(At(w, 5, c, c), 1.0f / 4.0f);
  EXPECT_FLOAT_EQ(At(w, 4, c + 1, c), 1.0f);  // x = 1, 2; y = 0, 1.
  EXPECT_FLOAT_EQ(At(w, 4, c - 1, c), 0.0f);  // Off the area.
  // The outer cell on the right takes every node from its range on, free share clipped.
  EXPECT_FLOAT_EQ(At(w, 4, kSide - 1, c), 1.0f);
  EXPECT_FLOAT_EQ(At(w, 7, kSide - 1, c), 1.0f);  // Where the far mass went.
  EXPECT_FLOAT_EQ(At(w, 7, c, c), 0.0f);
  EXPECT_FLOAT_EQ(At(w, 3, c, c), 0.0f);  // The fine source plane is dim here.
}

TEST(DetectorWindowTest, AnAreaWalledOffInsideALargerOneGivesTheSamePlanes) {
  const Area small = *Area::FromWalls(5, 4, {{2, 2}});
  std::vector<Cell> walls = {{2, 2}};
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 30; ++x) {
      if (x >= 5 || y >= 4) walls.push_back({x, y});
    }
  }
  const Area big = *Area::FromWalls(30, 30, walls);
  SearchState a(small), b(big);
  for (SearchState* s : {&a, &b}) {
    ASSERT_TRUE(s->Observe({{0, 0}, 30, 1}).ok());
    ASSERT_TRUE(s->Observe({{1, 0}, 80, 1}).ok());
  }
  std::vector<double> ma(static_cast<size_t>(small.num_nodes()), 0.1);
  std::vector<double> mb(static_cast<size_t>(big.num_nodes()), 0.0);
  for (Cell c : small.FreeCells()) mb[static_cast<size_t>(big.Index(c))] = 0.1;
  ma[static_cast<size_t>(small.Index({2, 2}))] = 0.0;
  EXPECT_EQ(Write(a, ma), Write(b, mb));
}

TEST(DetectorWindowTest, WithoutAPosteriorTheSourcePlanesStayDark) {
  const Area area = Area::Empty(6, 6);
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{3, 3}, 25, 1}).ok());
  const std::vector<float> w = Write(s, {});
  for (int j = 0; j < kSide; ++j) {
    for (int i = 0; i < kSide; ++i) {
      EXPECT_EQ(At(w, 3, i, j), 0.0f);
      EXPECT_EQ(At(w, 7, i, j), 0.0f);
    }
  }
}

}  // namespace
}  // namespace radsearch
