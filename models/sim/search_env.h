// One simulated search episode: the paper's environment (section 2.2, appendix A).
#ifndef RADSEARCH_MODELS_SIM_SEARCH_ENV_H_
#define RADSEARCH_MODELS_SIM_SEARCH_ENV_H_

#include <cstdint>
#include <memory>
#include <optional>

#include "absl/status/status.h"
#include "models/sim/area.h"
#include "models/sim/geometry.h"
#include "models/sim/radiation_field.h"
#include "models/sim/random.h"
#include "models/sim/search_state.h"
#include "models/sim/shortest_paths.h"

namespace radsearch {

struct SearchEnvOptions {
  // Background count rate b in counts per second (the authors' campus: 25 cps).
  double background_cps = 25.0;
  // Length of each measurement in seconds.
  double dwell_seconds = 1.0;
  // Episode length limit T in moves.
  int max_steps = 100;
  // End the episode when the detector reaches the source's node (the paper's rule).
  // Fixed scans turn this off: they run their whole pattern.
  bool end_at_source = true;
};

// What an episode is about.
struct EpisodeSpec {
  Cell start;                     // Must be a free node.
  Point source;                   // Must lie on the area with a free nearest node.
  double intensity_cps = 1000.0;  // Source term I in lambda = b + I / d^2; must be >= 0.
  std::uint64_t seed = 0;         // Seeds the Poisson draws.
};

struct StepResult {
  Measurement measurement;  // Taken after the move (at the same node if it failed).
  double reward = 0.0;      // +0.5 if the shortest-path distance fell, else -1.5.
  bool moved = false;       // False when the move ran into a wall or the border.
  bool done = false;        // The episode has ended.
};

// Reward per step (paper, equation 4).
inline constexpr double kRewardCloser = 0.5;
inline constexpr double kRewardNotCloser = -1.5;

// Not thread-safe; one per episode runner.
class SearchEnv {
 public:
  explicit SearchEnv(SearchEnvOptions options = {}) : options_(options) {}

  // Starts a new episode and takes the first measurement at the start node.
  absl::Status Reset(const Area& area, const EpisodeSpec& spec);

  // Moves (or fails to), measures, and scores. Requires an episode that is not done.
  StepResult Step(Move move);

  const SearchEnvOptions& options() const { return options_; }
  const Area& area() const { return field_->area(); }
  const RadiationField& field() const { return *field_; }
  const ShortestPaths& paths() const { return *paths_; }
  const Measurement& first_measurement() const { return first_; }
  Cell position() const { return position_; }
  Cell source_node() const { return source_node_; }
  int steps() const { return steps_; }
  bool done() const { return done_; }
  // True once the detector has stood on the source's node.
  bool found() const { return found_; }

 private:
  Measurement Measure();

  SearchEnvOptions options_;
  std::optional<RadiationField> field_;
  std::optional<ShortestPaths> paths_;
  Rng rng_;
  Measurement first_;
  Cell position_;
  Cell source_node_;
  int steps_ = 0;
  bool done_ = true;
  bool found_ = false;
};

// The strongest source the simulator models, cps: within the 0.1 m distance floor it gives
// 100 x this, 1e9 cps.
inline constexpr double kMaxSourceIntensityCps = 1e7;

// Checks a spec against an area: free start, source on the area with a free nearest
// node, intensity in 0..kMaxSourceIntensityCps (INVALID_ARGUMENT naming the limit).
absl::Status ValidateEpisode(const Area& area, const EpisodeSpec& spec);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_SEARCH_ENV_H_
