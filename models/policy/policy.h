// The navigator interface: given what a search has measured, where to move next.
#ifndef RADSEARCH_MODELS_POLICY_POLICY_H_
#define RADSEARCH_MODELS_POLICY_POLICY_H_

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "models/sim/area.h"
#include "models/sim/geometry.h"
#include "models/sim/search_state.h"

namespace radsearch {

class SourcePosterior;

// What a policy may know about a search before its first measurement.
struct SearchSetup {
  Cell start;
  // The true source: set only in simulation, and used only by the `oracle` policy
  // (a lower bound for evaluation); a live session never has it.
  std::optional<Point> true_source;
  // Seeds the policy's own random choices (e.g. the gradient search's softmax draws).
  std::uint64_t seed = 0;
  // The known background rate b of the measurements (cps), for policies that model the
  // counts (bayes; dqn with a source-plane model).
  double background_cps = 25.0;
  // How well that rate is known: the standard deviation of log b about log background_cps
  // (0.3: to within about 30 %), for policies that can learn it from the counts (bayes; dqn
  // with a source-plane model); 0 = known exactly.
  double background_uncertainty = 0.0;
};

// OK when setup.background_cps is finite and above 0, as a policy that models the counts
// needs it, and its uncertainty in 0..1; else INVALID_ARGUMENT naming `who`.
inline absl::Status CheckBackground(const SearchSetup& setup, const std::string& who) {
  if (!(setup.background_cps > 0.0 && std::isfinite(setup.background_cps))) {
    return absl::InvalidArgumentError(who + " needs a finite background rate above 0 cps");
  }
  if (!(setup.background_uncertainty >= 0.0 && setup.background_uncertainty <= 1.0)) {
    return absl::InvalidArgumentError(who + " needs a background uncertainty in 0..1");
  }
  return absl::OkStatus();
}

// A navigator. A policy never knows whether its measurements came from the simulator
// or from a real detector: it sees only the SearchState. One instance serves one search
// at a time and is not thread-safe; Reset() starts the next search.
class Policy {
 public:
  virtual ~Policy() = default;

  // The name it is registered under.
  virtual std::string name() const = 0;

  // Prepares for a new search on `area`. Fails when the policy cannot search this area
  // (too large for a network, an oracle without the true source, ...).
  virtual absl::Status Reset(const Area& area, const SearchSetup& setup) = 0;

  // The next move given the state after the latest measurement (state.started() holds),
  // or nullopt when the policy has nothing more to do (a fixed scan that has finished).
  // A returned move may run into a wall only if the policy says so in its comment.
  virtual std::optional<Move> NextMove(const SearchState& state) = 0;

  // Brings the policy to where NextMove(state) would leave it, without choosing the move: a
  // search rebuilt from its measurements replays them, and the move made after each is the
  // next measurement's. A later NextMove must answer as it would have. By default NextMove.
  virtual void Replay(const SearchState& state) { NextMove(state); }
  // True when a search ends on reaching the source's node; false for fixed patterns that
  // always run to their end.
  virtual bool StopsAtSource() const { return true; }

  // True when the policy keeps a posterior over the source for its search (hundreds of
  // KB, not a few): a planner caps how many such searches it holds. Valid after Reset.
  virtual bool KeepsPosterior() const { return false; }

  // What the policy holds for its search now, and the most it will hold over a search of
  // at most `max_steps` moves (an upper bound, for a planner's memory budget), bytes beyond
  // the object itself. Valid after Reset.
  virtual std::int64_t MemoryBytes() const { return 0; }
  virtual std::int64_t MostMemoryBytes(int /*max_steps*/) const { return 0; }

  // Whether the policy keeps a posterior over the source that a session may read its running
  // estimate, stopping rule and learned background from (SharedPosterior), instead of keeping
  // one of its own: a search then holds one posterior, not two. Valid after Reset.
  virtual bool SharesPosterior() const { return false; }
  // That posterior after taking in `state` (requires SharesPosterior()); it lives until the
  // next Reset.
  virtual const SourcePosterior* SharedPosterior(const SearchState& /*state*/) { return nullptr; }

  // The background rate (cps) the policy has learned from the measurements in `state`, for a
  // search whose background it was told only roughly (SearchSetup::background_uncertainty);
  // nullopt where it takes the told one as known. A planner gives it to its estimates.
  virtual std::optional<double> LearnedBackground(const SearchState& /*state*/) {
    return std::nullopt;
  }
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_POLICY_H_
