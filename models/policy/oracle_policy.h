// The lower bound: a navigator that knows where the source is.
#ifndef RADSEARCH_MODELS_POLICY_ORACLE_POLICY_H_
#define RADSEARCH_MODELS_POLICY_ORACLE_POLICY_H_

#include <optional>

#include "models/policy/policy.h"
#include "models/sim/shortest_paths.h"

namespace radsearch {

// Follows a shortest path (4-connected, around walls) to the true source's node, so its
// search time is the shortest path length: no search can be faster. Evaluation only:
// Reset fails without SearchSetup::true_source.
class OraclePolicy final : public Policy {
 public:
  std::string name() const override { return "oracle"; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override;
  std::optional<Move> NextMove(const SearchState& state) override;

 private:
  std::optional<ShortestPaths> paths_;
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_ORACLE_POLICY_H_
