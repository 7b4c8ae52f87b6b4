// The learned navigator: greedy moves of a trained Q-network (the paper's QL).
#ifndef RADSEARCH_MODELS_POLICY_DQN_POLICY_H_
#define RADSEARCH_MODELS_POLICY_DQN_POLICY_H_

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "models/estimate/source_plane.h"
#include "models/nn/q_network.h"
#include "models/policy/policy.h"
#include "models/policy/policy_setting.h"

namespace radsearch {

// Picks argmax_a Q(s, a) over the moves that do not run into a wall or the border (a
// trained network rarely wants those; masking saves the wasted step). An area smaller
// than the network's input is padded with walls (SearchState::WriteNetworkInput); a
// larger one is refused by Reset. The network is shared and never changed; the buffers of
// a forward pass belong to the calling thread, so an idle policy holds no memory beyond
// its pointer (a planner keeps thousands of them), except with a model that takes the
// source plane: the policy then keeps that plane's posterior for its search (about 0.3 MB
// on 10 x 10, updated once per measurement), which learns a background told only roughly
// (SearchSetup::background_uncertainty) as bayes's does. A model without the plane takes the
// background as known.
class DqnPolicy final : public Policy {
 public:
  // `revisit_penalty` is subtracted from a move's Q-value per measurement already taken
  // at the node it leads to (0 = the network's own choice). A greedy network can loop
  // between two nodes forever where its inputs barely change (behind a wall); this breaks
  // such loops at deployment. The registry's default is kDefaultRevisitPenalty (how it was
  // chosen: docs/training.md, "The loop breaker").
  static constexpr float kDefaultRevisitPenalty = 0.6f;
  // The settings it takes by name (revisit-penalty), and the penalty from them (checked by
  // CheckSettings).
  static std::vector<PolicySetting> Settings();
  static float RevisitPenaltyFrom(const PolicySettings& given);
  explicit DqnPolicy(std::shared_ptr<const nn::QNetwork> network, float revisit_penalty = 0.0f);

  std::string name() const override { return "dqn"; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override;
  std::optional<Move> NextMove(const SearchState& state) override;
  bool KeepsPosterior() const override { return source_plane_.has_value(); }
  // The source plane's posterior (models with the plane only); the network is shared.
  std::int64_t MemoryBytes() const override {
    return source_plane_ ? source_plane_->MemoryBytes() : 0;
  }
  std::int64_t MostMemoryBytes(int max_steps) const override {
    return source_plane_ ? source_plane_->MostBytes(max_steps + 1) : 0;
  }
  // With the source plane and an uncertain background: the plane's posterior mean of b.
  std::optional<double> LearnedBackground(const SearchState& state) override;

  // Q-values of the four moves (indexed by Move) for `state` (of the search Reset began,
  // when the model takes the source plane).
  std::array<float, kNumMoves> QValues(const SearchState& state);

  // The largest area (in nodes) the network takes.
  int max_width() const { return network_->spec().max_area_width(); }
  int max_height() const { return network_->spec().max_area_height(); }

 private:
  std::shared_ptr<const nn::QNetwork> network_;
  float revisit_penalty_;
  std::optional<SourcePlane> source_plane_;  // Models with the source plane only.
};

// The index of the largest of `q` among the moves from `position` that stay on free
// nodes of `area` (all four when none does); ties go to the first.
int MaskedArgmax(const float* q, const Area& area, Cell position);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_DQN_POLICY_H_
