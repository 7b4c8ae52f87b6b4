#include "models/sim/geometry.h"

#include <gtest/gtest.h>

namespace radsearch {
namespace {

TEST(GeometryTest, NeighborsAndOpposites) {
  const Cell c{3, 4};
  EXPECT_EQ(Neighbor(c, Move::kUp), (Cell{3, 5}));
  EXPECT_EQ(Neighbor(c, Move::kDown), (Cell{3, 3}));
  EXPECT_EQ(Neighbor(c, Move::kLeft), (Cell{2, 4}));
  EXPECT_EQ(Neighbor(c, Move::kRight), (Cell{4, 4}));
  for (Move m : kAllMoves) {
    EXPECT_EQ(Neighbor(Neighbor(c, m), Opposite(m)), c);
    EXPECT_EQ(MoveBetween(c, Neighbor(c, m)), m);
    EXPECT_EQ(ParseMove(MoveName(m)), m);
  }
  EXPECT_FALSE(MoveBetween(c, Cell{4, 5}).has_value());
  EXPECT_FALSE(ParseMove("north").has_value());
}

TEST(GeometryTest, NearestNodeRoundsHalfUp) {
  struct Case {
    Point p;
    Cell want;
  };
  const Case kCases[] = {
      {{5.2, 7.8}, {5, 8}}, {{-0.3, 0.0}, {0, 0}}, {{0.5, 0.49}, {1, 0}}, {{9.49, -0.5}, {9, 0}}};
  for (const Case& c : kCases) {
    EXPECT_EQ(NearestNode(c.p), c.want) << c.p.x << "," << c.p.y;
  }
}

}  // namespace
}  // namespace radsearch
