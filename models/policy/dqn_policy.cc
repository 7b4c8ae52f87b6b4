#include "models/policy/dqn_policy.h"

#include "absl/strings/str_cat.h"
#include "models/policy/bayes_policy.h"
#include "models/policy/detector_window.h"
#include "models/sim/search_env.h"
#include "models/sim/shortest_paths.h"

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

SourcePosteriorOptions DqnPolicy::WindowPosterior(double background_cps,
                                                  double background_uncertainty) {
  SourcePosteriorOptions o = BayesPolicy::DefaultPosterior();
  o.spacing = 1.0;
  o.max_positions = 0;
  o.max_intensity_cps = kMaxSourceIntensityCps;
  o.intensity_levels = 10;
  o.max_gain_bytes = 32 << 10;
  o.background_cps = background_cps;
  o.background_uncertainty = background_uncertainty;
  return o;
}

std::int64_t DqnPolicy::MemoryBytes() const {
  if (window_posterior_) return window_posterior_->MemoryBytes();
  return source_plane_ ? source_plane_->MemoryBytes() : 0;
}

std::int64_t DqnPolicy::MostMemoryBytes(int max_steps) const {
  if (window_posterior_) {
    return SourcePosterior::MostBytes(window_posterior_->area(), window_posterior_->options(),
                                      max_steps + 1);
  }
  return source_plane_ ? source_plane_->MostBytes(max_steps + 1) : 0;
}

void DqnPolicy::CatchUp(const SearchState& state) {
  if (source_plane_) source_plane_->CatchUp(state);
  if (window_posterior_) {
    const std::vector<Measurement>& h = state.history();
    for (; window_observed_ < h.size(); ++window_observed_) {
      window_posterior_->Observe(h[window_observed_]);
    }
  }
}

void DqnPolicy::Replay(const SearchState& state) { CatchUp(state); }

const SourcePosterior* DqnPolicy::SharedPosterior(const SearchState& state) {
  if (!window_posterior_) return nullptr;
  CatchUp(state);
  return &*window_posterior_;
}

absl::Status DqnPolicy::Reset(const Area& area, const SearchSetup& setup) {
  const nn::NetworkSpec& spec = network_->spec();
  const int planes = spec.input_channels;
  source_plane_.reset();
  window_posterior_.reset();
  window_observed_ = 0;
  background_cps_ = setup.background_cps;
  if (spec.view == nn::InputView::kDetectorWindow) {
    if (absl::Status s = CheckBackground(setup, "a dqn model"); !s.ok()) return s;
    if (area.width() > max_width() || area.height() > max_height()) {
      return absl::InvalidArgumentError(absl::StrCat("area is ", area.width(), " x ", area.height(),
                                                     " nodes but this dqn model takes at most ",
                                                     max_width(), " x ", max_height()));
    }
    window_posterior_.emplace(area,
                              WindowPosterior(setup.background_cps, setup.background_uncertainty));
    return absl::OkStatus();
  }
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

namespace {

// Per-thread buffers, rebuilt when this thread last ran another network.
struct Scratch {
  std::weak_ptr<const nn::QNetwork> network;
  nn::QNetwork::Workspace ws;
  nn::FloatVector input;
};

Scratch& ScratchFor(const std::shared_ptr<const nn::QNetwork>& network) {
  thread_local Scratch scratch;
  if (scratch.network.lock() != network) {
    scratch.network = network;
    scratch.ws = nn::QNetwork::Workspace();
    scratch.input.assign(static_cast<size_t>(network->input_size()), 0.0f);
  }
  return scratch;
}

}  // namespace

const float* DqnPolicy::NetworkInput(const SearchState& state) {
  Scratch& scratch = ScratchFor(network_);
  const nn::NetworkSpec& spec = network_->spec();
  CatchUp(state);
  if (window_posterior_) {
    const double b = window_posterior_->options().background_uncertainty > 0.0
                         ? window_posterior_->BackgroundMean()
                         : background_cps_;
    DetectorWindow::Write(state, window_posterior_->NodeMass(), b, spec.input_width,
                          spec.window_cell, scratch.input.data());
    return scratch.input.data();
  }
  const std::uint8_t* source = source_plane_ ? source_plane_->Values().data() : nullptr;
  WriteNetworkInput(state, source, {spec.input_width, spec.input_height, spec.input_channels},
                    scratch.input.data());
  return scratch.input.data();
}

std::array<float, kNumMoves> DqnPolicy::MoveFeatures(const SearchState& state) {
  std::array<float, kNumMoves> f = {0, 0, 0, 0};
  if (!window_posterior_ || network_->spec().move_features == 0) return f;
  CatchUp(state);
  const Area& area = state.area();
  const std::vector<double>& mass = window_posterior_->NodeMass();
  auto expected = [&](Cell from) {
    const ShortestPaths paths(area, from);
    const int far = area.width() * area.height();
    double e = 0.0;
    for (int j = 0; j < area.num_nodes(); ++j) {
      const double m = mass[static_cast<size_t>(j)];
      if (m <= 0.0) continue;
      const int d = paths.Distance(area.CellAt(j));
      e += m * (d == ShortestPaths::kUnreachable ? far : d);
    }
    return e;
  };
  const Cell here = state.position();
  const double now = expected(here);
  for (Move m : kAllMoves) {
    const Cell n = Neighbor(here, m);
    if (area.IsFree(n)) f[static_cast<int>(m)] = static_cast<float>(expected(n) - now);
  }
  return f;
}

std::array<float, kNumMoves> DqnPolicy::QValues(const SearchState& state) {
  const float* input = NetworkInput(state);
  const float* q = network_->Forward(input, 1, &ScratchFor(network_).ws);
  std::array<float, kNumMoves> out = {q[0], q[1], q[2], q[3]};
  if (network_->spec().move_features > 0) {
    const std::array<float, kNumMoves> f = MoveFeatures(state);
    const float w = network_->MoveFeatureWeight();
    for (int a = 0; a < kNumMoves; ++a)
      out[static_cast<size_t>(a)] += w * f[static_cast<size_t>(a)];
  }
  return out;
}

std::optional<double> DqnPolicy::LearnedBackground(const SearchState& state) {
  if (window_posterior_) {
    if (window_posterior_->options().background_uncertainty <= 0.0) return std::nullopt;
    CatchUp(state);
    return window_posterior_->BackgroundMean();
  }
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
