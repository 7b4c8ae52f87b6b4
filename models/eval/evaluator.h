// Many seeded searches of one policy, in parallel, summarised as in the paper.
#ifndef RADSEARCH_MODELS_EVAL_EVALUATOR_H_
#define RADSEARCH_MODELS_EVAL_EVALUATOR_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/eval/search_runner.h"
#include "models/policy/policy_registry.h"
#include "models/sim/scenarios.h"

namespace radsearch {

inline SearchOptions NoEstimate() {
  SearchOptions o;
  o.estimate = false;
  return o;
}

struct EvaluationOptions {
  std::string policy = "gradient";  // A PolicyRegistry name.
  PolicyOptions policy_options;
  int episodes = 200;
  // Episode i uses scenario generator seed DeriveSeed(seed, i): the same seed gives the
  // same sources and the same start for every policy, so policies are compared on
  // identical searches.
  std::uint64_t seed = 1;
  int threads = 2;  // Worker threads (each with its own policy instance).
  // Physics and limits; with search.estimate, every search ends with the ML estimate and
  // the summary carries the estimate errors.
  SearchOptions search = NoEstimate();
  // Called on the calling thread about every 0.2 s and once at the end.
  std::function<void(int done, int total)> progress;
};

// One search's two outcomes: found (the detector stood on the source's node) and stopped
// (the stopping rule fired).
struct EpisodeOutcome {
  // The search time, SearchRecord::search_time(): moves to the source's node, a failure at
  // the step limit.
  int steps = 0;
  bool found = false;
  int oracle_steps = 0;
  double total_reward = 0.0;
  // Set when the evaluation estimates: the estimate had a signal, and its errors.
  bool estimated = false;
  bool has_signal = false;
  double error_x = 0.0;          // |x_est - x_true|, metres.
  double error_y = 0.0;          // |y_est - y_true|, metres.
  double error_intensity = 0.0;  // |I_est - I_true| / I_true.
  Cell source_node{};            // The node nearest the true source.
  int search_steps = 0;  // Moves until the search ended (the rule, the limit, or the policy).
  bool stopped = false;  // The stopping rule fired.
  bool stopped_on_source = false;  // ... with the detector on the source's node.
  double stop_distance = 0.0;      // Metres from the detector's last node to the source.
};

struct EvaluationSummary {
  int episodes = 0;
  // Found: the detector stood on the source's node.
  int found = 0;
  double failure_rate = 0.0;      // Not found.
  double mean_steps = 0.0;        // Moves to the source's node; failures at the step limit.
  double mean_steps_found = 0.0;  // Over found episodes only (0 when none).
  // Stopped: the stopping rule fired, ending the search as the planner ends it.
  int stopped = 0;
  double stop_failure_rate = 0.0;   // Not stopped by the rule (the step limit, or a scan's end).
  double mean_search_steps = 0.0;   // Moves until the search ended, over all episodes.
  double mean_stop_steps = 0.0;     // Over stopped episodes only (0 when none).
  double mean_stop_distance = 0.0;  // Metres from the stop's node to the source, over stopped.
  int wrong_stops = 0;              // Stopped with the detector off the source's node.
  double mean_oracle_steps = 0.0;
  double mean_reward = 0.0;
  // Over estimated episodes whose estimate had a signal (0 when none).
  int estimates = 0;  // Episodes estimated.
  int estimates_with_signal = 0;
  double mean_error_x = 0.0;
  double mean_error_y = 0.0;
  double mean_error_intensity = 0.0;
  std::vector<EpisodeOutcome> outcomes;  // In episode order.
};

// Where on an area a policy loses time: per node (Area::Index order), the searches whose
// source's nearest node it is and their mean extra moves, steps - oracle_steps (failures
// at the steps they took; 0 where no search had its source there).
struct NodeExtraMoves {
  std::vector<int> searches;
  std::vector<double> mean_extra;
};
NodeExtraMoves ExtraMovesBySourceNode(const Area& area,
                                      const std::vector<EpisodeOutcome>& outcomes);

// Runs options.episodes searches drawn from `scenarios`. Fails on an unknown policy or
// an invalid scenario (the first error, by episode order).
absl::StatusOr<EvaluationSummary> Evaluate(const ScenarioGenerator& scenarios,
                                           const EvaluationOptions& options);

// The summary of a list of outcomes (exposed for tests and for experiment tables).
EvaluationSummary Summarize(std::vector<EpisodeOutcome> outcomes);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_EVAL_EVALUATOR_H_
