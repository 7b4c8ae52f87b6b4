#include "models/policy/oracle_policy.h"

namespace radsearch {

absl::Status OraclePolicy::Reset(const Area& area, const SearchSetup& setup) {
  if (!setup.true_source) {
    return absl::FailedPreconditionError(
        "the oracle policy needs the true source and runs only in simulation");
  }
  paths_.emplace(area, NearestNode(*setup.true_source));
  return absl::OkStatus();
}

std::optional<Move> OraclePolicy::NextMove(const SearchState& state) {
  return paths_->StepToward(state.position());
}

}  // namespace radsearch
