#include "models/policy/dqn_policy.h"

#include "absl/strings/str_cat.h"

namespace radsearch {

std::vector<PolicySetting> DqnPolicy::Settings() {
  return {{"revisit-penalty",
           absl::StrCat("cost per earlier measurement at a move's node (loop breaker; default ",
                        kDefaultRevisitPenalty, ")"),
           PolicySetting::Kind::kNumber, 0.0, 1e9}};
}

float DqnPolicy::RevisitPenaltyFrom(const PolicySettings& given) {
  return static_cast<float>(SettingOf(given, "revisit-penalty").value_or(kDefaultRevisitPenalty));
}

int MaskedArgmax(const float* q, const Area& area, Cell position) {
  int best = -1;
  for (int a = 0; a < kNumMoves; ++a) {
    if (!area.IsFree(Neighbor(position, static_cast<Move>(a)))) continue;
    if (best < 0 || q[a] > q[best]) best = a;
  }
  if (best >= 0) return best;
  best = 0;
  for (int a = 1; a < kNumMoves; ++a) {
    if (q[a] > q[best]) best = a;
  }
  return best;
}

DqnPolicy::DqnPolicy(std::shared_ptr<const nn::QNetwork> network, float revisit_penalty)
    : network_(std::move(network)), revisit_penalty_(revisit_penalty) {}

absl::Status DqnPolicy::Reset(const Area& area, const SearchSetup& setup) {
  const int planes = network_->spec().input_channels;
  if (!NetworkPlanesSupported(planes)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "this dqn model takes ", planes, " input planes; radsearch writes ",
        SearchState::kNumPlanes, ", ", SearchState::kLogRatePlanes, " or ", SourcePlane::kPlanes));
  }
  if (area.width() > max_width() || area.height() > max_height()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "area is ", area.width(), " x ", area.height(), " nodes but this dqn model takes at most ",
        max_width(), " x ", max_height(),
        "; policies that take any area: bayes, gradient, uniform1, uniform2, uniform3"));
  }
  source_plane_.reset();
  if (planes == SourcePlane::kPlanes) {
    if (absl::Status s = CheckBackground(setup, "a dqn model with the source plane"); !s.ok()) {
      return s;
    }
    source_plane_.emplace().Reset(area, setup.background_cps, setup.background_uncertainty);
  } else if (setup.background_uncertainty > 0.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "this dqn model takes the background as known: only a model with the source plane (",
        SourcePlane::kPlanes, " input planes) learns it from the counts"));
  }
  return absl::OkStatus();
}

std::array<float, kNumMoves> DqnPolicy::QValues(const SearchState& state) {
  // Per-thread buffers, rebuilt when this thread last ran another network.
  struct Scratch {
    std::weak_ptr<const nn::QNetwork> network;
    nn::QNetwork::Workspace ws;
    nn::FloatVector input;
  };
  thread_local Scratch scratch;
  if (scratch.network.lock() != network_) {
    scratch.network = network_;
    scratch.ws = nn::QNetwork::Workspace();
    scratch.input.assign(static_cast<size_t>(network_->input_size()), 0.0f);
  }
  const nn::NetworkSpec& spec = network_->spec();
  const std::uint8_t* source = nullptr;
  if (source_plane_) {
    source_plane_->CatchUp(state);
    source = source_plane_->Values().data();
  }
  WriteNetworkInput(state, source, {spec.input_width, spec.input_height, spec.input_channels},
                    scratch.input.data());
  const float* q = network_->Forward(scratch.input.data(), 1, &scratch.ws);
  return {q[0], q[1], q[2], q[3]};
}

std::optional<double> DqnPolicy::LearnedBackground(const SearchState& state) {
  if (!source_plane_ || !source_plane_->LearnsBackground()) return std::nullopt;
  source_plane_->CatchUp(state);
  return source_plane_->BackgroundMean();
}

std::optional<Move> DqnPolicy::NextMove(const SearchState& state) {
  std::array<float, kNumMoves> q = QValues(state);
  if (revisit_penalty_ != 0.0f) {
    for (Move m : kAllMoves) {
      q[static_cast<int>(m)] -=
          revisit_penalty_ * state.MeasurementCount(Neighbor(state.position(), m));
    }
  }
  return static_cast<Move>(MaskedArgmax(q.data(), state.area(), state.position()));
}

}  // namespace radsearch
