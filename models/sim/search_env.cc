#include "models/sim/search_env.h"

#include <cmath>
#include <random>

#include "absl/strings/str_cat.h"
#include "common/number_text.h"

namespace radsearch {

absl::Status ValidateEpisode(const Area& area, const EpisodeSpec& spec) {
  if (!area.IsFree(spec.start)) {
    return absl::InvalidArgumentError(
        absl::StrCat("start (", spec.start.x, ", ", spec.start.y, ") is ",
                     area.InBounds(spec.start) ? "a wall node" : "off the area"));
  }
  if (!std::isfinite(spec.source.x) || !std::isfinite(spec.source.y) ||
      !area.Contains(spec.source)) {
    return absl::InvalidArgumentError(
        absl::StrCat("source (", spec.source.x, ", ", spec.source.y, ") lies off the area"));
  }
  const Cell node = NearestNode(spec.source);
  if (!area.IsFree(node)) {
    return absl::InvalidArgumentError(absl::StrCat("source (", spec.source.x, ", ", spec.source.y,
                                                   ") lies in wall node (", node.x, ", ", node.y,
                                                   ")"));
  }
  if (!std::isfinite(spec.intensity_cps) || spec.intensity_cps < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("intensity must be finite and >= 0, got ", spec.intensity_cps));
  }
  if (spec.intensity_cps > kMaxSourceIntensityCps) {
    return absl::InvalidArgumentError(
        absl::StrCat("intensity ", ExactText(spec.intensity_cps), " cps is above the ",
                     ExactText(kMaxSourceIntensityCps),
                     " cps the simulator models (within its 0.1 m distance floor that gives ",
                     ExactText(100.0 * kMaxSourceIntensityCps), " cps)"));
  }
  return absl::OkStatus();
}

absl::Status SearchEnv::Reset(const Area& area, const EpisodeSpec& spec) {
  if (absl::Status s = ValidateEpisode(area, spec); !s.ok()) return s;
  source_node_ = NearestNode(spec.source);
  ShortestPaths paths(area, source_node_);
  if (paths.Distance(spec.start) == ShortestPaths::kUnreachable) {
    return absl::InvalidArgumentError(absl::StrCat("source node (", source_node_.x, ", ",
                                                   source_node_.y,
                                                   ") cannot be reached from the start"));
  }
  paths_.emplace(std::move(paths));
  field_.emplace(area, spec.source, spec.intensity_cps, options_.background_cps);
  rng_.seed(DeriveSeed(spec.seed, 0x5e4c));
  position_ = spec.start;
  steps_ = 0;
  found_ = position_ == source_node_;
  done_ = (found_ && options_.end_at_source) || options_.max_steps <= 0;
  first_ = Measure();
  return absl::OkStatus();
}

Measurement SearchEnv::Measure() {
  const double mean = field_->Rate(position_) * options_.dwell_seconds;
  const double counts = static_cast<double>(std::poisson_distribution<std::int64_t>(mean)(rng_));
  return Measurement{position_, counts, options_.dwell_seconds};
}

StepResult SearchEnv::Step(Move move) {
  StepResult result;
  const int before = paths_->Distance(position_);
  const Cell next = Neighbor(position_, move);
  result.moved = field_->area().IsFree(next);
  if (result.moved) position_ = next;
  ++steps_;
  const int after = paths_->Distance(position_);
  result.reward = (after < before) ? kRewardCloser : kRewardNotCloser;
  result.measurement = Measure();
  if (position_ == source_node_) found_ = true;
  done_ = (found_ && options_.end_at_source) || steps_ >= options_.max_steps;
  result.done = done_;
  return result;
}

}  // namespace radsearch
