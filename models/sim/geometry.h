// Grid geometry shared by the simulator, the policies and the services.
//
// Coordinates are metres. Grid node (x, y) sits at the point (x, y); (0, 0) is the
// lower-left node and y grows upwards. Node (x, y) owns the unit square
// [x - 0.5, x + 0.5] x [y - 0.5, y + 0.5].
#ifndef RADSEARCH_MODELS_SIM_GEOMETRY_H_
#define RADSEARCH_MODELS_SIM_GEOMETRY_H_

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

namespace radsearch {

// A grid node.
struct Cell {
  int x = 0;
  int y = 0;

  friend bool operator==(Cell a, Cell b) { return a.x == b.x && a.y == b.y; }
  friend bool operator!=(Cell a, Cell b) { return !(a == b); }
};

// A continuous position in metres.
struct Point {
  double x = 0.0;
  double y = 0.0;
};

inline Point CenterOf(Cell c) { return {static_cast<double>(c.x), static_cast<double>(c.y)}; }

// The node whose unit square holds `p`; a point on a shared edge goes to the node
// above / to the right (floor(x + 0.5)).
inline Cell NearestNode(Point p) {
  return {static_cast<int>(std::floor(p.x + 0.5)), static_cast<int>(std::floor(p.y + 0.5))};
}

inline double SquaredDistance(Point a, Point b) {
  const double dx = a.x - b.x;
  const double dy = a.y - b.y;
  return dx * dx + dy * dy;
}

// The four moves of the paper. The numeric order is the order of the Q-network's
// outputs and of the API's enum (shifted by one for MOVE_UNSPECIFIED).
enum class Move : std::uint8_t { kUp = 0, kDown = 1, kLeft = 2, kRight = 3 };

inline constexpr std::array<Move, 4> kAllMoves = {Move::kUp, Move::kDown, Move::kLeft,
                                                  Move::kRight};
inline constexpr int kNumMoves = 4;

// The node one step from `c` in direction `m` (it may lie off the area).
inline Cell Neighbor(Cell c, Move m) {
  switch (m) {
    case Move::kUp:
      return {c.x, c.y + 1};
    case Move::kDown:
      return {c.x, c.y - 1};
    case Move::kLeft:
      return {c.x - 1, c.y};
    case Move::kRight:
      return {c.x + 1, c.y};
  }
  return c;
}

inline Move Opposite(Move m) {
  switch (m) {
    case Move::kUp:
      return Move::kDown;
    case Move::kDown:
      return Move::kUp;
    case Move::kLeft:
      return Move::kRight;
    case Move::kRight:
      return Move::kLeft;
  }
  return m;
}

// "up", "down", "left", "right".
std::string_view MoveName(Move m);

// The inverse of MoveName; nullopt for anything else.
std::optional<Move> ParseMove(std::string_view name);

// The move that takes `from` to the 4-neighbour `to`; nullopt when they are not adjacent.
std::optional<Move> MoveBetween(Cell from, Cell to);

inline int ManhattanDistance(Cell a, Cell b) { return std::abs(a.x - b.x) + std::abs(a.y - b.y); }

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_GEOMETRY_H_
