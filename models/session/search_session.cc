#include "models/session/search_session.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"

namespace radsearch {

const char* SearchEndName(SearchEnd end) {
  switch (end) {
    case SearchEnd::kRunning:
      return "running";
    case SearchEnd::kSourceReached:
      return "source reached";
    case SearchEnd::kStepLimit:
      return "step limit";
    case SearchEnd::kPolicyFinished:
      return "the policy has finished";
  }
  return "?";
}

SearchSession::SearchSession(const Area& area, Policy* policy, SearchSessionOptions options)
    : options_(std::move(options)), policy_(policy), state_(area) {}

absl::StatusOr<std::unique_ptr<SearchSession>> SearchSession::Create(const Area& area,
                                                                     std::unique_ptr<Policy> policy,
                                                                     SearchSessionOptions options) {
  if (!policy) return absl::InvalidArgumentError("a search session needs a policy");
  Policy* p = policy.get();
  std::unique_ptr<SearchSession> s(new SearchSession(area, p, std::move(options)));
  s->owned_policy_ = std::move(policy);
  return Start(std::move(s));
}

absl::StatusOr<std::unique_ptr<SearchSession>> SearchSession::Create(const Area& area,
                                                                     Policy* policy,
                                                                     SearchSessionOptions options) {
  if (policy == nullptr) return absl::InvalidArgumentError("a search session needs a policy");
  return Start(std::unique_ptr<SearchSession>(new SearchSession(area, policy, std::move(options))));
}

absl::StatusOr<std::unique_ptr<SearchSession>> SearchSession::Start(
    std::unique_ptr<SearchSession> s) {
  const SearchSessionOptions& o = s->options_;
  const Area& area = s->state_.area();
  if (!area.IsFree(o.start)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "start (", o.start.x, ", ", o.start.y, ") ",
        area.InBounds(o.start)
            ? "is a wall"
            : absl::StrCat("lies off the ", area.width(), " x ", area.height(), " area")));
  }
  RADSEARCH_RETURN_IF_ERROR(CheckBackground(o.background_cps));
  if (o.max_steps < 0) {
    return absl::InvalidArgumentError(absl::StrCat("max_steps must be >= 0, got ", o.max_steps));
  }
  if (!(o.stop_probability > 0.0 && o.stop_probability <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("the stopping probability must be in (0, 1], got ", o.stop_probability));
  }
  SearchSetup setup;
  setup.start = o.start;
  setup.true_source = o.true_source;
  setup.seed = o.seed;
  setup.background_cps = o.background_cps;
  setup.background_uncertainty = o.background_uncertainty;
  RADSEARCH_RETURN_IF_ERROR(s->policy_->Reset(area, setup));

  if (!s->policy_->SharesPosterior()) {
    s->grid_ = o.grid && o.grid->area().Hash() == area.Hash()
                   ? o.grid
                   : std::make_shared<CandidateGrid>(area);
    s->warm_ = std::make_unique<float[]>(static_cast<size_t>(s->grid_->num_candidates()));
  }
  s->estimator_.background_cps = o.background_cps;
  if (o.min_intensity_cps) s->estimator_.min_intensity_cps = *o.min_intensity_cps;
  if (o.max_intensity_cps) s->estimator_.max_intensity_cps = *o.max_intensity_cps;
  return s;
}

RunningEstimate EstimateFromPosterior(const SourcePosterior& posterior, Cell detector,
                                      const RunningEstimatorOptions& options) {
  RunningEstimate r;
  SourceEstimate e = posterior.Estimate();
  r.spread_x = e.sigma_x;
  r.spread_y = e.sigma_y;
  const double floor = posterior.spacing() / std::sqrt(12.0);
  e.sigma_x = std::max(e.sigma_x, floor);
  e.sigma_y = std::max(e.sigma_y, floor);
  e.intensity_cps =
      std::clamp(e.intensity_cps, options.min_intensity_cps, options.max_intensity_cps);
  r.estimate = e;
  // Positions a grid step apart stand for the squares around them: the reach takes in every
  // position whose square it touches (on one position per node, the node and its four
  // neighbours), and the fit of the stopping rule then picks the node.
  r.probability_near_detector =
      posterior.MassWithin({static_cast<double>(detector.x), static_cast<double>(detector.y)},
                           options.reach_radius + posterior.spacing() / 2);
  return r;
}

absl::StatusOr<Guidance> SearchSession::Observe(const Measurement& m) { return Take(m, true); }

absl::StatusOr<Guidance> SearchSession::Replay(const Measurement& m) { return Take(m, false); }

absl::StatusOr<Guidance> SearchSession::Take(const Measurement& m, bool decide) {
  if (ended()) {
    return absl::FailedPreconditionError(absl::StrCat("the search has ended after ", state_.steps(),
                                                      " moves (", SearchEndName(end_), ")"));
  }
  if (!state_.started() && !(m.position == options_.start)) {
    return absl::InvalidArgumentError(
        absl::StrCat("the first measurement must be at the start node (", options_.start.x, ", ",
                     options_.start.y, "), not (", m.position.x, ", ", m.position.y, ")"));
  }
  RADSEARCH_RETURN_IF_ERROR(state_.Observe(m));

  // A background told only roughly: the estimates take the one the policy has learned.
  if (const std::optional<double> learned = policy_->LearnedBackground(state_)) {
    estimator_.background_cps = *learned;
    learned_background_ = true;
  }
  const RunningEstimate running = grid_ ? EstimateRunning(*grid_, state_, estimator_, warm_.get())
                                        : EstimateFromPosterior(*policy_->SharedPosterior(state_),
                                                                state_.position(), estimator_);
  last_running_ = running;

  Guidance g;
  g.estimate = running.estimate;
  g.background_cps = estimator_.background_cps;
  g.source_probability = running.probability_near_detector;
  g.source_reached = g.source_probability >= options_.stop_probability &&
                     running.estimate.has_signal && FitHoldsTheNode(running.estimate.position);
  g.steps = state_.steps();
  if (g.source_reached) {
    end_ = SearchEnd::kSourceReached;
  } else if (g.steps >= options_.max_steps) {
    end_ = SearchEnd::kStepLimit;
  } else if (decide) {
    g.next_move = policy_->NextMove(state_);
    if (!g.next_move) end_ = SearchEnd::kPolicyFinished;
  } else {
    policy_->Replay(state_);
  }
  g.end = end_;
  return g;
}

namespace {

// The session object, its options, the last estimate and the policy object, bytes (a
// generous round figure).
constexpr std::int64_t kSessionBaseBytes = 8 << 10;

// A search's state and running estimate on `area`: the per-node sums, `measurements` of
// history (a vector's capacity at most doubles past its size), the warm intensities.
std::int64_t StateBytes(const Area& area, std::int64_t measurements, const CandidateGrid* grid) {
  return std::int64_t{area.num_nodes()} * (8 + 8 + 4) +
         measurements * static_cast<std::int64_t>(sizeof(Measurement)) +
         (grid ? std::int64_t{grid->num_candidates()} * 4 : 0);
}

}  // namespace

std::int64_t SearchSession::MemoryBytes() const {
  std::int64_t visited = 0;
  for (int i = 0; i < state_.area().num_nodes(); ++i) {
    visited += state_.MeasurementCount(state_.area().CellAt(i)) > 0 ? 1 : 0;
  }
  return kSessionBaseBytes +
         StateBytes(state_.area(), static_cast<std::int64_t>(state_.history().capacity()),
                    grid_.get()) +
         (grid_ ? visited * grid_->RowBytes() : 0) + policy_->MemoryBytes();
}

std::int64_t SearchSession::MostMemoryBytes() const {
  // Measurements: one per move and the first; a failed move measures again where it is.
  const std::int64_t measurements = std::int64_t{options_.max_steps} + 1;
  const std::int64_t visited = grid_ ? std::min<std::int64_t>(measurements, grid_->size()) : 0;
  const std::int64_t bytes =
      kSessionBaseBytes + StateBytes(state_.area(), 2 * measurements, grid_.get()) +
      (grid_ ? visited * grid_->RowBytes() : 0) + policy_->MostMemoryBytes(options_.max_steps);
  // And an eighth for the allocator's overhead and the decisions' per-thread scratch: a
  // planner's peak RSS grew by 25.1 MiB over one 512-move bayes search on an open 64 x 64
  // area, against 24.8 MiB counted without it.
  return bytes + bytes / 8;
}

bool SearchSession::FitHoldsTheNode(Point running) const {
  const Cell here = state_.position();
  if (NearestNode(running) != here) return false;
  // The rule asks only whether the fit lies in this node's square, and the running estimate
  // already puts the source within reach of it: a window around the node finds the same
  // maximum at a cost that does not grow with the area.
  MlEstimatorOptions mo = MlOptionsOf(estimator_);
  mo.window_center = here;
  mo.window_radius = kStopFitWindow;
  absl::StatusOr<SourceEstimate> fit = EstimateSource(state_.area(), state_.history(), mo);
  return fit.ok() && fit->has_signal && NearestNode(fit->position) == here;
}

std::optional<SourceEstimate> SearchSession::FinalEstimate(bool refine, bool* refined) const {
  if (refined != nullptr) *refined = false;
  if (!state_.started()) return std::nullopt;
  std::optional<SourceEstimate> out;
  if (last_running_) out = last_running_->estimate;
  if (refine) {
    const RunningEstimate* last = last_running_ ? &*last_running_ : nullptr;
    absl::StatusOr<SourceEstimate> e =
        RefineEstimate(state_.area(), state_.history(), estimator_, last);
    if (e.ok()) {
      out = *e;
      if (refined != nullptr) *refined = true;
    }
  }
  return out;
}

}  // namespace radsearch
