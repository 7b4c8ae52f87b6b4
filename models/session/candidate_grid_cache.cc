#include "models/session/candidate_grid_cache.h"

namespace radsearch {

std::shared_ptr<const CandidateGrid> CandidateGridCache::For(const Area& area) {
  const std::string hash = area.Hash();
  std::lock_guard<std::mutex> lock(mu_);
  auto& [grid, used] = grids_[hash];
  used = ++clock_;
  if (grid) return grid;
  grid = std::make_shared<const CandidateGrid>(area);
  std::shared_ptr<const CandidateGrid> result = grid;
  while (static_cast<int>(grids_.size()) > capacity_) {
    auto oldest = grids_.begin();
    for (auto it = grids_.begin(); it != grids_.end(); ++it) {
      if (it->second.second < oldest->second.second) oldest = it;
    }
    grids_.erase(oldest);
  }
  return result;
}

int CandidateGridCache::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(grids_.size());
}

}  // namespace radsearch
