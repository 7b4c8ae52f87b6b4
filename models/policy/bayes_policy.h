// A Bayesian navigator that needs no training: policy `bayes`.
#ifndef RADSEARCH_MODELS_POLICY_BAYES_POLICY_H_
#define RADSEARCH_MODELS_POLICY_BAYES_POLICY_H_

#include <memory>
#include <optional>
#include <vector>

#include "models/estimate/source_posterior.h"
#include "models/policy/policy.h"
#include "models/sim/shortest_paths.h"

namespace radsearch {

// Keeps a SourcePosterior over (position, intensity) and moves to the free neighbour n
// with the lowest
//   score(n) = E_post[ D(n, node of the source) ] - info_weight * 0.5 * log(1 + Var/Mean)
//              + revisit_penalty * (measurements already taken at n)
// where D is the shortest-path distance around walls (so no layout can trap it: every
// move lowers the posterior-expected path length or buys information), and Var / Mean
// are the posterior variance and mean of the expected counts of a measurement at n (a
// Gaussian approximation of the information the measurement carries about the source).
// The revisit term breaks the one loop the greedy rule has: where walls hide the source,
// measurements stop changing the posterior, and two neighbours can keep pointing at
// each other. Ties go to the first of up, down, left, right.
class BayesPolicy final : public Policy {
 public:
  struct Options {
    SourcePosteriorOptions posterior;
    double info_weight = 0.0;  // 0: the information bonus did not pay (see the README).

    double revisit_penalty = 0.15;
    double dwell_seconds = 1.0;  // Assumed dwell of the next measurement.
    // SourceReached() when the posterior puts at least this probability on the
    // detector's node being the source's nearest node.
    double stop_probability = 0.95;
  };

  explicit BayesPolicy(Options options) : options_(options) {}

  std::string name() const override { return "bayes"; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override;
  std::optional<Move> NextMove(const SearchState& state) override;
  bool KeepsPosterior() const override { return true; }

  // The posterior after the measurements seen so far (requires Reset).
  const SourcePosterior& posterior() const { return *posterior_; }

  // The stopping rule: the posterior probability that the source's node is the
  // detector's node is at least options.stop_probability (after taking in `state`).
  bool SourceReached(const SearchState& state);

 private:
  void CatchUp(const SearchState& state);
  const ShortestPaths& PathsFrom(Cell node);

  Options options_;
  std::optional<SourcePosterior> posterior_;
  size_t observed_ = 0;
  std::vector<std::unique_ptr<ShortestPaths>> paths_;  // BFS from each node, on demand.
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_BAYES_POLICY_H_
