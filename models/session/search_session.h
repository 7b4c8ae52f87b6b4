// One search from its first measurement to its end: what the detector has measured, the
// navigator, the running estimate, the background the navigator learns, and the stopping
// rule. Every search runs through it: the planner's live sessions, the lab's simulated
// searches, the trainer's evaluation and the reproduced experiments. It never knows whether
// its measurements come from the simulator or from a real detector, and knows nothing of
// gRPC.
#ifndef RADSEARCH_MODELS_SESSION_SEARCH_SESSION_H_
#define RADSEARCH_MODELS_SESSION_SEARCH_SESSION_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "models/estimate/ml_estimator.h"
#include "models/estimate/running_estimator.h"
#include "models/estimate/source_posterior.h"
#include "models/policy/policy.h"
#include "models/sim/search_state.h"

namespace radsearch {

// The running estimate is EstimateRunning's on the area's CandidateGrid, except where the policy
// shares its posterior (Policy::SharesPosterior): the estimate, the probability near the
// detector and the learned background are then read from that posterior (EstimateFromPosterior),
// and the session keeps no estimate state of its own.
// Its stopping rule is the one below with that estimate and probability.
//
// The stopping rule: a search has reached the source when its running estimate puts at
// least kDefaultStopProbability (SearchSessionOptions::stop_probability) on the source lying
// within reach of the detector's node (RunningEstimatorOptions::reach_radius, 0.75 m), and
// the maximum-likelihood fit of every measurement so far (EstimateSource, computed only once
// the first part holds, over positions within kStopFitWindow metres of the node) lies in
// that node's square, as does the running estimate's position. The reach alone
// also fires on a neighbour of the source's node whose reach covers a source near their
// shared border; the positions keep the stop on the node that holds the source.
inline constexpr double kDefaultStopProbability = 0.95;
inline constexpr double kStopFitWindow = 2.0;

struct SearchSessionOptions {
  Cell start;                           // Where the first measurement must be taken.
  double background_cps = 25.0;         // The background the search is told, cps (> 0).
  double background_uncertainty = 0.0;  // SearchSetup::background_uncertainty; 0 = known.
  int max_steps = 100;                  // Moves after which the search ends (>= 0).
  std::uint64_t seed = 0;               // The policy's own random choices.
  // The true source: simulation only, for the evaluation-only `oracle`.
  std::optional<Point> true_source;
  // What is known of the source's strength, cps: bounds the running and the final estimate
  // (the policy takes its own copy through its options). Unset = unbounded.
  std::optional<double> min_intensity_cps;
  std::optional<double> max_intensity_cps;
  double stop_probability = kDefaultStopProbability;  // The stopping rule above.
  // The candidate grid of the area (CandidateGridCache shares one among searches); null =
  // the session builds its own.
  std::shared_ptr<const CandidateGrid> grid;
};

// The running estimate from a posterior over the source: its mean position and intensity, the
// spreads about them (each sigma at least the position grid's own, spacing / sqrt(12)),
// has_signal where the position is pinned within 1 m, the intensity within the options'
// bounds, and the mass of the positions whose grid squares reach within options.reach_radius
// of `detector`'s node (within reach_radius + spacing / 2 of its centre: on one position per
// node, the node and its four neighbours; the stopping rule's fit then tells them apart).
RunningEstimate EstimateFromPosterior(const SourcePosterior& posterior, Cell detector,
                                      const RunningEstimatorOptions& options);

// Why a search ended.
enum class SearchEnd {
  kRunning,         // It has not.
  kSourceReached,   // The stopping rule fired.
  kStepLimit,       // max_steps moves were made.
  kPolicyFinished,  // The policy had no next move (a fixed scan at its end).
};
const char* SearchEndName(SearchEnd end);  // "running", "source reached", ...

// The answer to one measurement.
struct Guidance {
  std::optional<Move> next_move;    // Unset once the search has ended.
  SourceEstimate estimate;          // The running estimate after the measurement.
  double source_probability = 0.0;  // Of the source within reach of the detector's node.
  bool source_reached = false;      // The stopping rule fired.
  SearchEnd end = SearchEnd::kRunning;
  int steps = 0;                // Moves made so far.
  double background_cps = 0.0;  // What the estimate took: the told one, or the learned one.
  bool ended() const { return end != SearchEnd::kRunning; }
};

// Not thread-safe: one caller at a time (the planner holds a lock per session).
class SearchSession {
 public:
  // A session that owns `policy`; Resets it for this search. INVALID_ARGUMENT for a start
  // that is not free, a bad background or step limit; the policy's Reset error otherwise.
  static absl::StatusOr<std::unique_ptr<SearchSession>> Create(const Area& area,
                                                               std::unique_ptr<Policy> policy,
                                                               SearchSessionOptions options);
  // The same with a policy that the caller owns and that outlives the session (an
  // evaluation reuses one instance per thread for many searches).
  static absl::StatusOr<std::unique_ptr<SearchSession>> Create(const Area& area, Policy* policy,
                                                               SearchSessionOptions options);

  // Takes the next measurement: the first at options.start, each later one at the node of
  // the previous one (a move that failed) or a free neighbour of it. Updates the running
  // estimate (with the background the policy has learned, if it learns one), applies the
  // stopping rule and the step limit, and asks the policy for the next move while the
  // search goes on. INVALID_ARGUMENT for a measurement that cannot be the next (nothing
  // changes), FAILED_PRECONDITION once the search has ended.
  absl::StatusOr<Guidance> Observe(const Measurement& m);

  // Observe for a search being rebuilt from its measurements: the same, but the policy only
  // replays the measurement (Policy::Replay) and the guidance has no next move; the next
  // measurement says the move made. A search the measurement ends is ended as by Observe.
  absl::StatusOr<Guidance> Replay(const Measurement& m);

  // The estimate the search ends with: the last running estimate or, with `refine`, the full
  // maximum-likelihood fit of every measurement (RefineEstimate, ~10 ms on 10 x 10; the
  // running estimate stands where the fit fails; `refined`, if given, says whether it did not).
  // Unset before the first measurement.
  std::optional<SourceEstimate> FinalEstimate(bool refine, bool* refined = nullptr) const;

  const SearchState& state() const { return state_; }
  const Policy& policy() const { return *policy_; }
  const SearchSessionOptions& options() const { return options_; }
  SearchEnd end() const { return end_; }
  bool ended() const { return end_ != SearchEnd::kRunning; }
  // The background the estimates take now: the policy's learned one, else the told one.
  double background_cps() const { return estimator_.background_cps; }
  // Whether the background is learned from the counts (the policy reported one).
  bool learns_background() const { return learned_background_; }

  // What the search holds now, bytes: its state, the running estimate's intensities, the
  // policy's MemoryBytes, and the kernel rows of the nodes it has measured at (the area's
  // grid may share them with other searches; each search counts its own).
  std::int64_t MemoryBytes() const;
  // The most memory the search will hold, to options.max_steps moves: the most MemoryBytes()
  // and an eighth for the allocator and per-thread scratch.
  std::int64_t MostMemoryBytes() const;

 private:
  SearchSession(const Area& area, Policy* policy, SearchSessionOptions options);
  // Observe (`decide`) or Replay.
  absl::StatusOr<Guidance> Take(const Measurement& m, bool decide);
  // The second part of the stopping rule above, given the running estimate's position.
  bool FitHoldsTheNode(Point running) const;
  static absl::StatusOr<std::unique_ptr<SearchSession>> Start(std::unique_ptr<SearchSession> s);

  SearchSessionOptions options_;
  std::unique_ptr<Policy> owned_policy_;  // Null when the caller owns the policy.
  Policy* policy_;
  SearchState state_;
  std::shared_ptr<const CandidateGrid> grid_;  // Null where the policy shares its posterior.
  RunningEstimatorOptions estimator_;
  std::unique_ptr<float[]> warm_;  // Per candidate: the last profile intensity.
  std::optional<RunningEstimate> last_running_;
  SearchEnd end_ = SearchEnd::kRunning;
  bool learned_background_ = false;
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SESSION_SEARCH_SESSION_H_
