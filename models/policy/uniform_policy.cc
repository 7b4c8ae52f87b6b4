#include "models/policy/uniform_policy.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace radsearch {

UniformScanPolicy::Options UniformScanPolicy::PaperScan(int level) {
  switch (level) {
    case 1:
      return {4, 1, 1, 2};
    case 2:
      return {3, 0, 0, 2};
    default:
      return {2, 1, 0, 0};
  }
}

std::vector<Cell> UniformScanPolicy::Waypoints(const Area& area, const Options& options) {
  std::vector<Cell> out;
  const int spacing = std::max(1, options.lane_spacing);
  const int lo = std::clamp(options.first_col, 0, area.width() - 1);
  const int hi = std::clamp(area.width() - 1 - options.end_inset, lo, area.width() - 1);
  int lane = 0;
  for (int row = std::max(0, options.first_row); row < area.height(); row += spacing, ++lane) {
    for (int k = 0; k <= hi - lo; ++k) {
      const Cell c{lane % 2 == 0 ? lo + k : hi - k, row};
      if (area.IsFree(c)) out.push_back(c);
    }
  }
  return out;
}

absl::Status UniformScanPolicy::Reset(const Area& area, const SearchSetup&) {
  if (options_.lane_spacing < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat(name_, ": lane spacing must be >= 1, got ", options_.lane_spacing));
  }
  area_ = area;
  waypoints_ = Waypoints(area, options_);
  next_ = 0;
  paths_.reset();
  return absl::OkStatus();
}

std::optional<Move> UniformScanPolicy::NextMove(const SearchState& state) {
  const Cell here = state.position();
  while (next_ < waypoints_.size()) {
    if (waypoints_[next_] == here) {
      ++next_;
      continue;
    }
    if (!paths_ || paths_->target() != waypoints_[next_]) paths_.emplace(*area_, waypoints_[next_]);
    if (std::optional<Move> m = paths_->StepToward(here)) return m;
    ++next_;  // Cut off by walls: skip it.
  }
  return std::nullopt;
}

}  // namespace radsearch
