// The running estimate's candidate grids of recent areas, shared by every search on them.
#ifndef RADSEARCH_MODELS_SESSION_CANDIDATE_GRID_CACHE_H_
#define RADSEARCH_MODELS_SESSION_CANDIDATE_GRID_CACHE_H_

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "models/estimate/running_estimator.h"
#include "models/sim/area.h"

namespace radsearch {

// Keeps the grids of the `capacity` areas used last (by Area::Hash), so that the next search
// on one of them starts with the kernel rows its predecessors computed. A search holds its
// own reference: eviction never pulls a grid from under it. Thread-safe.
class CandidateGridCache {
 public:
  explicit CandidateGridCache(int capacity = 64) : capacity_(capacity < 1 ? 1 : capacity) {}

  // The grid of `area`, built on first use.
  std::shared_ptr<const CandidateGrid> For(const Area& area);

  int size() const;

 private:
  const int capacity_;
  mutable std::mutex mu_;
  // By area hash: the grid and the time of its last use (a counter), for the LRU.
  std::map<std::string, std::pair<std::shared_ptr<const CandidateGrid>, std::uint64_t>> grids_;
  std::uint64_t clock_ = 0;
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SESSION_CANDIDATE_GRID_CACHE_H_
