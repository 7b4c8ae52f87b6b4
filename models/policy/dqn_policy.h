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
// trained network rarely wants those; masking saves the wasted step). The network is shared
// and never changed; the buffers of a forward pass belong to the calling thread. What a
// search keeps depends on the model's input view (nn::InputView):
//  - the whole area (the authors' networks, such as dqn-10x10): an area smaller than the
//    input is padded with walls (SearchState::WriteNetworkInput), a larger one is refused by
//    Reset. An idle policy holds nothing but its pointer, except with a model that takes
//    the source plane: it then keeps that plane's posterior (about 0.3 MB on 10 x 10), which
//    learns a background told only roughly (SearchSetup::background_uncertainty) as bayes's
//    does. A model without the plane takes the background as known.
//  - the detector window (models/policy/detector_window.h): any area up to 64 x 64. The
//    policy keeps one SourcePosterior on a grid of one position per node (WindowPosterior),
//    updated once per measurement, whose node masses the window shows; it learns an
//    uncertain background too. A decision costs that update, one pass over the area's
//    nodes to write the window, and a forward pass whose size does not depend on the area.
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

  // The posterior of a detector-window model, for a search over `background_cps` known to
  // within `background_uncertainty`: one position per node (on every area size, no
  // max_positions), bayes's intensity prior on 10 levels from 10 cps to the strongest source
  // the simulator models (a step of x 4.6; the closed form takes over where counts pin the
  // intensity finer), 32 KiB of gain rows: a whole search (SearchSession::MemoryBytes) then
  // holds at most 64 KiB on 10 x 10 and 1 MiB on 64 x 64.
  static SourcePosteriorOptions WindowPosterior(double background_cps,
                                                double background_uncertainty);

  std::string name() const override { return "dqn"; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override;
  std::optional<Move> NextMove(const SearchState& state) override;
  // Takes in the measurements (the posterior, where the model keeps one); the network is
  // not run, as its move is a function of the state.
  void Replay(const SearchState& state) override;
  bool KeepsPosterior() const override { return source_plane_ || window_posterior_; }
  // The posterior kept (see the class comment); the network is shared.
  std::int64_t MemoryBytes() const override;
  std::int64_t MostMemoryBytes(int max_steps) const override;
  // Detector-window models share their posterior with the session.
  bool SharesPosterior() const override { return window_posterior_.has_value(); }
  const SourcePosterior* SharedPosterior(const SearchState& state) override;
  // With a posterior and an uncertain background: its posterior mean of b.
  std::optional<double> LearnedBackground(const SearchState& state) override;

  // Q-values of the four moves (indexed by Move) for `state` (of the search Reset began,
  // when the model keeps a posterior).
  std::array<float, kNumMoves> QValues(const SearchState& state);

  // The move features of a model that takes them (NetworkSpec::move_features), indexed by
  // Move: E[D(n, s)] - E[D(here, s)] for the node n a move leads to, D the shortest path
  // around walls to the source's node s, the expectation over the posterior (nodes that n
  // cannot reach count at the longest path any node has); 0 for a move into a wall. A change
  // in -1..1 moves: -1 where every unit of mass is one move nearer. Zeros for other models.
  // Four BFS and four passes over the nodes.
  std::array<float, kNumMoves> MoveFeatures(const SearchState& state);

  // The network input for `state`, as QValues gives it to the network (input_size()
  // floats; valid until the thread's next call).
  const float* NetworkInput(const SearchState& state);

  // The largest area (in nodes) the network takes.
  int max_width() const { return network_->spec().max_area_width(); }
  int max_height() const { return network_->spec().max_area_height(); }

 private:
  // Brings the posterior (if any) up to `state`.
  void CatchUp(const SearchState& state);

  std::shared_ptr<const nn::QNetwork> network_;
  float revisit_penalty_;
  std::optional<SourcePlane> source_plane_;  // Whole-area models with the source plane only.
  // Detector-window models: the posterior, the measurements it has taken, and the told
  // background.
  std::optional<SourcePosterior> window_posterior_;
  size_t window_observed_ = 0;
  double background_cps_ = 25.0;
};

// The index of the largest of `q` among the moves from `position` that stay on free
// nodes of `area` (all four when none does); ties go to the first.
int MaskedArgmax(const float* q, const Area& area, Cell position);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_DQN_POLICY_H_
