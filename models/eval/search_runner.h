// Plays one simulated search: a SearchEnv feeding a Policy through a SearchState, the
// same loop a live planner session runs with a real detector in place of the simulator.
#ifndef RADSEARCH_MODELS_EVAL_SEARCH_RUNNER_H_
#define RADSEARCH_MODELS_EVAL_SEARCH_RUNNER_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/estimate/ml_estimator.h"
#include "models/policy/policy.h"
#include "models/sim/search_env.h"

namespace radsearch {

struct SearchOptions {
  SearchEnvOptions env;  // Physics and episode limits (end_at_source is overridden
                         // by the policy's StopsAtSource()).
  bool estimate = true;  // Run the maximum-likelihood estimate after the search.
  // Its background is the one told (below), or the one the policy learned
  // (Policy::LearnedBackground).
  MlEstimatorOptions estimator;
  // The background rate the policy and the estimate are told, in cps, where it is not the
  // one the simulated counts have (env.background_cps): a survey team's background figure is
  // a measurement of its own, and may be off. 0 = the true one.
  double told_background_cps = 0.0;
  // How well the policy is told it knows the background (SearchSetup); 0 = exactly.
  double background_uncertainty = 0.0;
};

struct SearchRecord {
  std::string policy;
  std::vector<Measurement> path;           // The start measurement, then one per move.
  int steps = 0;                           // Moves made.
  bool found = false;                      // The detector stood on the source's node.
  double total_reward = 0.0;               // Sum of the paper's per-step rewards.
  int oracle_steps = 0;                    // Shortest path from the start to the source's node.
  std::optional<SourceEstimate> estimate;  // Set when SearchOptions::estimate.
};

// Runs `policy` on one episode. The policy is Reset with the true source (so `oracle`
// works) and `policy_seed`. Fails when the episode or the policy's Reset is invalid.
absl::StatusOr<SearchRecord> RunSearch(const Area& area, const EpisodeSpec& spec, Policy& policy,
                                       std::uint64_t policy_seed, const SearchOptions& options);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_EVAL_SEARCH_RUNNER_H_
