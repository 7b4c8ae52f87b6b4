#include "models/eval/search_runner.h"

namespace radsearch {

absl::StatusOr<SearchRecord> RunSearch(const Area& area, const EpisodeSpec& spec, Policy& policy,
                                       std::uint64_t policy_seed, const SearchOptions& options) {
  SearchEnvOptions env_options = options.env;
  env_options.end_at_source = policy.StopsAtSource();
  SearchEnv env(env_options);
  if (absl::Status s = env.Reset(area, spec); !s.ok()) return s;
  const double told_background =
      options.told_background_cps > 0.0 ? options.told_background_cps : env_options.background_cps;
  SearchSetup setup{spec.start, spec.source, policy_seed, told_background,
                    options.background_uncertainty};
  if (absl::Status s = policy.Reset(area, setup); !s.ok()) return s;

  SearchRecord record;
  record.policy = policy.name();
  record.oracle_steps = env.paths().Distance(spec.start);
  SearchState state(area);
  auto observe = [&](const Measurement& m) -> absl::Status {
    record.path.push_back(m);
    return state.Observe(m);
  };
  if (absl::Status s = observe(env.first_measurement()); !s.ok()) return s;
  while (!env.done()) {
    const std::optional<Move> move = policy.NextMove(state);
    if (!move) break;
    const StepResult step = env.Step(*move);
    record.total_reward += step.reward;
    if (absl::Status s = observe(step.measurement); !s.ok()) return s;
  }
  record.steps = env.steps();
  record.found = env.found();
  if (options.estimate) {
    MlEstimatorOptions est_options = options.estimator;
    est_options.background_cps = policy.LearnedBackground(state).value_or(told_background);
    absl::StatusOr<SourceEstimate> est = EstimateSource(area, state.history(), est_options);
    if (!est.ok()) return est.status();
    record.estimate = *est;
  }
  return record;
}

}  // namespace radsearch
