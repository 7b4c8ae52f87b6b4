#include "models/sim/shortest_paths.h"

namespace radsearch {

ShortestPaths::ShortestPaths(const Area& area, Cell target)
    : width_(area.width()),
      height_(area.height()),
      target_(target),
      dist_(static_cast<size_t>(area.num_nodes()), kUnreachable) {
  if (!area.IsFree(target)) return;
  std::vector<Cell> queue;
  queue.reserve(area.num_nodes());
  dist_[area.Index(target)] = 0;
  queue.push_back(target);
  for (size_t head = 0; head < queue.size(); ++head) {
    const Cell c = queue[head];
    const int next = dist_[area.Index(c)] + 1;
    for (Move m : kAllMoves) {
      const Cell n = Neighbor(c, m);
      if (!area.IsFree(n) || dist_[area.Index(n)] != kUnreachable) continue;
      dist_[area.Index(n)] = next;
      queue.push_back(n);
    }
  }
}

std::optional<Move> ShortestPaths::StepToward(Cell from) const {
  const int d = Distance(from);
  if (d <= 0) return std::nullopt;
  for (Move m : kAllMoves) {
    if (Distance(Neighbor(from, m)) == d - 1) return m;
  }
  return std::nullopt;
}

std::vector<Cell> ShortestPaths::PathFrom(Cell from) const {
  std::vector<Cell> path;
  if (Distance(from) == kUnreachable) return path;
  path.push_back(from);
  while (std::optional<Move> m = StepToward(from)) {
    from = Neighbor(from, *m);
    path.push_back(from);
  }
  return path;
}

}  // namespace radsearch
