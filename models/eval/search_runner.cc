#include "models/eval/search_runner.h"

#include <cmath>

#include "common/status_macros.h"

namespace radsearch {

absl::StatusOr<SearchRecord> RunSearch(const Area& area, const EpisodeSpec& spec, Policy& policy,
                                       std::uint64_t policy_seed, const SearchOptions& options) {
  SearchEnvOptions env_options = options.env;
  env_options.end_at_source = false;
  SearchEnv env(env_options);
  RADSEARCH_RETURN_IF_ERROR(env.Reset(area, spec));

  SearchSessionOptions so;
  so.start = spec.start;
  so.background_cps =
      options.told_background_cps > 0.0 ? options.told_background_cps : env_options.background_cps;
  so.background_uncertainty = options.background_uncertainty;
  so.max_steps = env_options.max_steps;
  so.seed = policy_seed;
  so.true_source = spec.source;
  so.min_intensity_cps = options.min_intensity_cps;
  so.max_intensity_cps = options.max_intensity_cps;
  so.stop_probability = options.stop_probability;
  if (options.grids) so.grid = options.grids->For(area);
  RADSEARCH_ASSIGN_OR_RETURN(std::unique_ptr<SearchSession> session,
                             SearchSession::Create(area, &policy, so));

  SearchRecord record;
  record.policy = policy.name();
  record.oracle_steps = env.paths().Distance(spec.start);
  record.step_limit = env_options.max_steps;
  record.found = env.found();
  RADSEARCH_ASSIGN_OR_RETURN(Guidance g, session->Observe(env.first_measurement()));
  while (g.next_move) {
    const StepResult step = env.Step(*g.next_move);
    if (!record.found) {
      record.total_reward += step.reward;
      if (env.found()) {
        record.found = true;
        record.found_steps = env.steps();
      }
    }
    RADSEARCH_ASSIGN_OR_RETURN(g, session->Observe(step.measurement));
  }
  record.path = session->state().history();
  record.steps = session->state().steps();
  record.end = session->end();
  record.final_node = session->state().position();
  record.final_distance = std::sqrt(SquaredDistance(CenterOf(record.final_node), spec.source));
  if (options.estimate) record.estimate = session->FinalEstimate(/*refine=*/true);
  return record;
}

}  // namespace radsearch
