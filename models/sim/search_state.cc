#include "models/sim/search_state.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/number_text.h"

namespace radsearch {

SearchState::SearchState(Area area)
    : area_(std::move(area)),
      sum_counts_(static_cast<size_t>(area_.num_nodes()), 0.0),
      sum_dwell_(static_cast<size_t>(area_.num_nodes()), 0.0),
      num_measurements_(static_cast<size_t>(area_.num_nodes()), 0) {}

void SearchState::Reset(const Area& area) {
  area_ = area;
  const size_t n = static_cast<size_t>(area_.num_nodes());
  sum_counts_.assign(n, 0.0);
  sum_dwell_.assign(n, 0.0);
  num_measurements_.assign(n, 0);
  history_.clear();
  max_mean_rate_ = 0.0;
  max_stale_ = false;
  max_measurements_ = 0;
}

double SearchState::MaxMeanRate() const {
  if (max_stale_) {
    max_mean_rate_ = 0.0;
    for (int j = 0; j < area_.num_nodes(); ++j) {
      if (num_measurements_[j] > 0) {
        max_mean_rate_ = std::max(max_mean_rate_, sum_counts_[j] / sum_dwell_[j]);
      }
    }
    max_stale_ = false;
  }
  return max_mean_rate_;
}

absl::Status SearchState::Validate(const Measurement& m) const {
  const Cell p = m.position;
  if (!area_.InBounds(p)) {
    return absl::InvalidArgumentError(absl::StrCat("position (", p.x, ", ", p.y, ") lies off the ",
                                                   area_.width(), " x ", area_.height(), " area"));
  }
  if (area_.IsWall(p)) {
    return absl::InvalidArgumentError(
        absl::StrCat("position (", p.x, ", ", p.y, ") is a wall node"));
  }
  if (started() && ManhattanDistance(p, position()) > 1) {
    const Cell c = position();
    return absl::InvalidArgumentError(absl::StrCat("position (", p.x, ", ", p.y,
                                                   ") is not reachable in one move from (", c.x,
                                                   ", ", c.y, ")"));
  }
  if (!std::isfinite(m.dwell_seconds) || m.dwell_seconds <= 0.0 ||
      m.dwell_seconds > kMaxDwellSeconds) {
    return absl::InvalidArgumentError(absl::StrCat("dwell must be in (0, ",
                                                   ExactText(kMaxDwellSeconds), "] seconds, got ",
                                                   ExactText(m.dwell_seconds)));
  }
  if (!std::isfinite(m.counts) || m.counts < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("counts must be a finite number >= 0, got ", ExactText(m.counts)));
  }
  if (m.counts / m.dwell_seconds > kMaxCountRateCps) {
    return absl::InvalidArgumentError(
        absl::StrCat("count rate ", ExactText(m.counts / m.dwell_seconds),
                     " cps is beyond any detector (limit ", kMaxCountRateCps, " cps)"));
  }
  return absl::OkStatus();
}

absl::Status CheckBackground(double cps, const std::string& what) {
  if (std::isfinite(cps) && cps >= kMinBackgroundCps && cps <= kMaxBackgroundCps) {
    return absl::OkStatus();
  }
  return absl::InvalidArgumentError(absl::StrCat(what, " must be in ", ExactText(kMinBackgroundCps),
                                                 "..", ExactText(kMaxBackgroundCps), " cps, got ",
                                                 ExactText(cps)));
}

absl::Status SearchState::Observe(const Measurement& m) {
  if (absl::Status s = Validate(m); !s.ok()) return s;
  const int i = NodeIndex(m.position);
  sum_counts_[i] += m.counts;
  sum_dwell_[i] += m.dwell_seconds;
  num_measurements_[i] += 1;
  history_.push_back(m);
  // The maximum only grows, except when the node that held it falls: then recompute lazily.
  const double mean = sum_counts_[i] / sum_dwell_[i];
  if (!max_stale_) {
    if (mean >= max_mean_rate_) {
      max_mean_rate_ = mean;
    } else if (num_measurements_[i] > 1) {
      max_stale_ = true;
    }
  }
  max_measurements_ = std::max(max_measurements_, num_measurements_[i]);
  return absl::OkStatus();
}

double SearchState::MeanRate(Cell c) const {
  if (!area_.InBounds(c)) return 0.0;
  const int i = NodeIndex(c);
  return num_measurements_[i] > 0 ? sum_counts_[i] / sum_dwell_[i] : 0.0;
}

int SearchState::MeasurementCount(Cell c) const {
  return area_.InBounds(c) ? num_measurements_[NodeIndex(c)] : 0;
}

void SearchState::WriteNetworkInput(float* out, int out_width, int out_height, int planes) const {
  const int pw = out_width;
  const int ps = out_width * out_height;
  float* map = out;
  float* mean = out + ps;
  float* count = out + 2 * ps;
  float* log_rate = planes > kNumPlanes ? out + 3 * ps : nullptr;
  std::fill(map, map + ps, kWallValue);
  std::fill(mean, mean + (planes - 1) * ps, 0.0f);
  static const double log_top = std::log1p(kLogRateTop);
  for (int y = 0; y < area_.height(); ++y) {
    for (int x = 0; x < area_.width(); ++x) {
      if (area_.IsFree({x, y})) map[(y + 1) * pw + (x + 1)] = kFreeValue;
    }
  }
  const double max_rate = MaxMeanRate();
  const double mean_scale = max_rate > 0.0 ? 1.0 / max_rate : 0.0;
  const double count_scale = max_measurements_ > 0 ? 1.0 / max_measurements_ : 0.0;
  for (int i = 0; i < area_.num_nodes(); ++i) {
    if (num_measurements_[i] == 0) continue;
    const Cell c = area_.CellAt(i);
    const int pi = (c.y + 1) * pw + (c.x + 1);
    const double rate = sum_counts_[i] / sum_dwell_[i];
    mean[pi] = static_cast<float>(rate * mean_scale);
    if (log_rate) log_rate[pi] = static_cast<float>(std::log1p(rate) / log_top);
    count[pi] = static_cast<float>(num_measurements_[i] * count_scale);
  }
  if (started()) {
    const Cell p = position();
    map[(p.y + 1) * pw + (p.x + 1)] = kDetectorValue;
  }
}

}  // namespace radsearch
