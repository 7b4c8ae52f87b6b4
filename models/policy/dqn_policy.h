// The learned navigator: greedy moves of a trained Q-network (the paper's QL).
#ifndef RADSEARCH_MODELS_POLICY_DQN_POLICY_H_
#define RADSEARCH_MODELS_POLICY_DQN_POLICY_H_

#include <array>
#include <memory>
#include <vector>

#include "models/nn/q_network.h"
#include "models/policy/policy.h"

namespace radsearch {

// Picks argmax_a Q(s, a) over the moves that do not run into a wall or the border (a
// trained network rarely wants those; masking saves the wasted step). An area smaller
// than the network's input is padded with walls (SearchState::WriteNetworkInput); a
// larger one is refused by Reset. The network is shared and never changed.
class DqnPolicy final : public Policy {
 public:
  explicit DqnPolicy(std::shared_ptr<const nn::QNetwork> network);

  std::string name() const override { return "dqn"; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override;
  std::optional<Move> NextMove(const SearchState& state) override;

  // Q-values of the four moves (indexed by Move) for `state`.
  std::array<float, kNumMoves> QValues(const SearchState& state);

  // The largest area (in nodes) the network takes.
  int max_width() const { return network_->spec().input_width - 2; }
  int max_height() const { return network_->spec().input_height - 2; }

 private:
  std::shared_ptr<const nn::QNetwork> network_;
  nn::QNetwork::Workspace ws_;
  std::vector<float> input_;
};

// The index of the largest of `q` among the moves from `position` that stay on free
// nodes of `area` (all four when none does); ties go to the first.
int MaskedArgmax(const float* q, const Area& area, Cell position);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_DQN_POLICY_H_
