// 4-connected shortest-path distances around walls (breadth-first search).
#ifndef RADSEARCH_MODELS_SIM_SHORTEST_PATHS_H_
#define RADSEARCH_MODELS_SIM_SHORTEST_PATHS_H_

#include <optional>
#include <vector>

#include "models/sim/area.h"
#include "models/sim/geometry.h"

namespace radsearch {

// Distances in moves from every node of an area to one target node. Immutable after
// construction; thread-safe for reads.
class ShortestPaths {
 public:
  static constexpr int kUnreachable = -1;

  // Runs the BFS from `target`. A wall or off-area target leaves every node unreachable.
  ShortestPaths(const Area& area, Cell target);

  Cell target() const { return target_; }

  // Moves from `from` to the target, or kUnreachable (walls, off the area, cut off).
  int Distance(Cell from) const {
    return (from.x >= 0 && from.y >= 0 && from.x < width_ && from.y < height_)
               ? dist_[from.y * width_ + from.x]
               : kUnreachable;
  }

  // A move from `from` that lowers the distance by one, trying up, down, left, right in
  // that order; nullopt at the target or when the target cannot be reached.
  std::optional<Move> StepToward(Cell from) const;

  // The nodes of one shortest path from `from` to the target, both included; empty when
  // unreachable.
  std::vector<Cell> PathFrom(Cell from) const;

 private:
  int width_;
  int height_;
  Cell target_;
  std::vector<int> dist_;
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_SHORTEST_PATHS_H_
