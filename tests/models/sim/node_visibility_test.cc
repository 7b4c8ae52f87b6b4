#include "models/sim/node_visibility.h"

#include <gtest/gtest.h>

#include "models/sim/radiation_field.h"

namespace radsearch {
namespace {

// Whether the centre of `a` sees the centre and the (inset) corners of b's square.
bool SeesSquare(const Area& area, Cell a, Cell b) {
  if (!area.IsFree(a) || !area.IsFree(b)) return false;
  for (const Point p :
       {Point{b.x + 0.0, b.y + 0.0}, Point{b.x - 0.45, b.y - 0.45}, Point{b.x - 0.45, b.y + 0.45},
        Point{b.x + 0.45, b.y - 0.45}, Point{b.x + 0.45, b.y + 0.45}}) {
    if (SegmentBlocked(area, CenterOf(a), p)) return false;
  }
  return true;
}

TEST(NodeVisibilityTest, MatchesTheSegmentTestOnEveryPair) {
  const Area a = *Area::FromLayoutText(
      "......\n"
      ".##...\n"
      ".#..#.\n"
      "....#.\n"
      "......\n");
  const NodeVisibility v(a);
  int blocked = 0;
  for (int i = 0; i < a.num_nodes(); ++i) {
    for (int j = 0; j < a.num_nodes(); ++j) {
      const Cell ci = a.CellAt(i);
      const Cell cj = a.CellAt(j);
      const bool sees = SeesSquare(a, ci, cj);
      EXPECT_EQ(v.Sees(i, j), sees) << i << " " << j;
      if (a.IsFree(ci) && a.IsFree(cj) && !sees) ++blocked;
    }
  }
  EXPECT_GT(blocked, 0);  // The walls hide something.
}

TEST(NodeVisibilityTest, ASquareHalfHiddenByAWallCornerIsNotSeen) {
  // Some node's centre is in sight of another's past a wall's corner while part of its
  // square is not: such a pair does not count as seen.
  const Area a = *Area::FromLayoutText(
      ".....\n"
      ".....\n"
      "..#..\n"
      ".....\n");
  const NodeVisibility v(a);
  int half_hidden = 0;
  for (const Cell from : a.FreeCells()) {
    for (const Cell to : a.FreeCells()) {
      if (SegmentBlocked(a, CenterOf(from), CenterOf(to)) || SeesSquare(a, from, to)) continue;
      ++half_hidden;
      EXPECT_FALSE(v.Sees(a.Index(from), a.Index(to)));
    }
  }
  EXPECT_GT(half_hidden, 0);
}

TEST(NodeVisibilityTest, AnOpenAreaSeesEverywhere) {
  const Area a = Area::Empty(6, 9);
  const NodeVisibility v(a);
  for (int i = 0; i < a.num_nodes(); ++i) {
    for (int j = 0; j < a.num_nodes(); ++j) EXPECT_TRUE(v.Sees(i, j));
  }
}

TEST(NodeVisibilityTest, AreasWithTheSameWallsShareOneMatrix) {
  const Area a = *Area::FromLayoutText("..#\n...\n");
  const Area same = *Area::FromLayoutText("..#\n...\n");
  const Area other = *Area::FromLayoutText(".#.\n...\n");
  const auto va = NodeVisibility::For(a);
  EXPECT_EQ(va, NodeVisibility::For(same));
  EXPECT_NE(va, NodeVisibility::For(other));
  EXPECT_FALSE(va->Sees(0, a.Index({2, 1})));  // A wall node is never seen.
  EXPECT_EQ(va->MemoryBytes(), static_cast<std::int64_t>(a.num_nodes() * sizeof(std::uint64_t)));
}

}  // namespace
}  // namespace radsearch
