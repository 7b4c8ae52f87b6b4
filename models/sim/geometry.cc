#include "models/sim/geometry.h"

namespace radsearch {

std::string_view MoveName(Move m) {
  switch (m) {
    case Move::kUp:
      return "up";
    case Move::kDown:
      return "down";
    case Move::kLeft:
      return "left";
    case Move::kRight:
      return "right";
  }
  return "?";
}

std::optional<Move> ParseMove(std::string_view name) {
  for (Move m : kAllMoves) {
    if (MoveName(m) == name) return m;
  }
  return std::nullopt;
}

std::optional<Move> MoveBetween(Cell from, Cell to) {
  for (Move m : kAllMoves) {
    if (Neighbor(from, m) == to) return m;
  }
  return std::nullopt;
}

}  // namespace radsearch
