// The paper's gradient search (appendix C.1).
#ifndef RADSEARCH_MODELS_POLICY_GRADIENT_POLICY_H_
#define RADSEARCH_MODELS_POLICY_GRADIENT_POLICY_H_

#include <array>
#include <optional>
#include <vector>

#include "models/policy/policy.h"
#include "models/policy/policy_setting.h"
#include "models/sim/random.h"

namespace radsearch {

// Moves along the rising radiation gradient with softmax randomness.
//
// How the gradient g_d of direction d is computed from the mean-counts plane, with
// m(n) = MeanRate(n) / MaxMeanRate() (the plane the network sees, in [0, 1]), c the
// detector's node and n_d its neighbour in direction d (1 m away):
//   - n_d visited:                       g_d = m(n_d) - m(c)          [per metre]
//   - n_d unvisited, n_-d visited:        g_d = m(c) - m(n_-d)         (the slope behind
//                                         c, continued forward)
//   - neither visited:                    g_d = 0                      (no information)
//   - n_d a wall or off the area:         d is not a candidate (probability 0), so the
//                                         detector never walks into a wall.
// The move is drawn from softmax(g_d / q) over the candidates. q defaults to the paper's
// tuned values: 0.16 on areas without interior walls, 0.35 with (`radsearch-lab
// tune-gradient` repeats the tuning).
class GradientPolicy final : public Policy {
 public:
  static constexpr double kPaperQNoWalls = 0.16;
  static constexpr double kPaperQWalls = 0.35;

  struct Options {
    // Fixed temperature; unset = kPaperQNoWalls or kPaperQWalls by the area.
    std::optional<double> q;
  };

  explicit GradientPolicy(Options options) : options_(options) {}

  // The settings it takes by name (q), and its options from them (checked by CheckSettings).
  static std::vector<PolicySetting> Settings();
  static Options OptionsFrom(const PolicySettings& given);

  std::string name() const override { return "gradient"; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override;
  std::optional<Move> NextMove(const SearchState& state) override;

  // The temperature in use after Reset().
  double q() const { return q_; }

  // The directional gradients as defined above (NaN marks a non-candidate direction),
  // indexed by Move; exposed for tests.
  static std::array<double, kNumMoves> Gradients(const SearchState& state);

 private:
  Options options_;
  double q_ = kPaperQNoWalls;
  Rng rng_;
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_GRADIENT_POLICY_H_
