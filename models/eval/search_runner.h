// Plays one simulated search: a SearchEnv as the detector, feeding a SearchSession, the
// object a live planner session runs with a real detector. The session's stopping rule
// ends the search, as it does in the planner; the simulator only measures.
#ifndef RADSEARCH_MODELS_EVAL_SEARCH_RUNNER_H_
#define RADSEARCH_MODELS_EVAL_SEARCH_RUNNER_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/estimate/ml_estimator.h"
#include "models/policy/policy.h"
#include "models/session/candidate_grid_cache.h"
#include "models/session/search_session.h"
#include "models/sim/search_env.h"

namespace radsearch {

struct SearchOptions {
  // Physics and the step limit (SearchSessionOptions::max_steps). end_at_source is not read:
  // the session's stopping rule ends a search, never the simulator's knowledge of the source.
  SearchEnvOptions env;
  // End with the session's final estimate (SearchSession::FinalEstimate with refine).
  bool estimate = true;
  // What the search is told of the source's strength, cps: bounds the estimates (as the
  // planner's StartSearch does). Unset = unbounded.
  std::optional<double> min_intensity_cps;
  std::optional<double> max_intensity_cps;
  // The background rate the policy and the estimates are told, in cps, where it is not the
  // one the simulated counts have (env.background_cps): a survey team's background figure is
  // a measurement of its own, and may be off. 0 = the true one.
  double told_background_cps = 0.0;
  // How well the policy is told it knows the background (SearchSetup); 0 = exactly.
  double background_uncertainty = 0.0;
  double stop_probability = kDefaultStopProbability;  // The session's stopping rule.
  // Shares candidate grids among searches on the same areas; null = one per search.
  std::shared_ptr<CandidateGridCache> grids;
};

// Both outcomes of a search: found (the detector stood on the source's node, at some move)
// and stopped (the stopping rule fired: where, and how far from the source).
struct SearchRecord {
  std::string policy;
  std::vector<Measurement> path;        // The start measurement, then one per move.
  int steps = 0;                        // Moves made until the search ended.
  bool found = false;                   // The detector stood on the source's node.
  int found_steps = 0;                  // Moves to the first time it did (when found).
  SearchEnd end = SearchEnd::kRunning;  // Why the search ended.
  Cell final_node;                      // Where the detector stood at the end.
  double final_distance = 0.0;          // Metres from final_node's centre to the source.
  // Sum of the paper's per-step rewards up to the move that found the source (the paper's
  // episode ends there), or over the whole search when it did not.
  double total_reward = 0.0;
  int oracle_steps = 0;                    // Shortest path from the start to the source's node.
  int step_limit = 0;                      // The search's max_steps.
  std::optional<SourceEstimate> estimate;  // Set when SearchOptions::estimate.

  // The paper's search time: moves to the source's node; a search that never stood there
  // counts at the step limit ("not found within T moves"), also where it ended sooner.
  int search_time() const { return found ? found_steps : step_limit; }
  // The stopping rule ended the search.
  bool stopped() const { return end == SearchEnd::kSourceReached; }
};

// Runs `policy` on one episode. The policy is Reset with the true source (so `oracle`
// works) and `policy_seed`. Fails when the episode or the policy's Reset is invalid.
absl::StatusOr<SearchRecord> RunSearch(const Area& area, const EpisodeSpec& spec, Policy& policy,
                                       std::uint64_t policy_seed, const SearchOptions& options);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_EVAL_SEARCH_RUNNER_H_
