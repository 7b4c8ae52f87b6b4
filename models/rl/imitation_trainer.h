// Training a detector-window navigator by imitation of `bayes` (DAgger: Ross, Gordon and
// Bagnell, 2011), over sites of many sizes and families.
#ifndef RADSEARCH_MODELS_RL_IMITATION_TRAINER_H_
#define RADSEARCH_MODELS_RL_IMITATION_TRAINER_H_

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/nn/adam.h"
#include "models/nn/q_network.h"
#include "models/policy/dqn_policy.h"
#include "models/sim/scenarios.h"

namespace radsearch::rl {

// Where the navigator learns: each scenario draws a family and a side, then a seeded layout
// of it (GenerateSite; "paper" is the paper's training walls, TrainingScenarios, on that
// side), a uniform free start, a source uniform in the square of a free node reachable from
// it (not the start's), and an intensity log-uniform in [min, max]. With layouts (a
// fine-tune), a share layout_share of the scenarios are on one of them instead.
struct NavigatorScenarioOptions {
  std::vector<int> sizes = {10, 14, 20, 26, 32, 40, 48, 64};
  // "open", "obstacles", "floor", "warehouse" (SiteFamily names) and "paper".
  std::vector<std::string> families = {"open", "obstacles", "floor", "paper"};
  double min_intensity_cps = 200.0;
  double max_intensity_cps = 20000.0;
  std::vector<Area> layouts;
  double layout_share = 0.0;
};

class NavigatorScenarios final : public ScenarioGenerator {
 public:
  // Fails on an unknown family, a side off Area's range, or a bad intensity range.
  static absl::StatusOr<std::shared_ptr<const NavigatorScenarios>> Create(
      NavigatorScenarioOptions options);
  Scenario Generate(std::uint64_t seed) const override;

 private:
  explicit NavigatorScenarios(NavigatorScenarioOptions options) : options_(std::move(options)) {}
  NavigatorScenarioOptions options_;
};

// The detector-window network of the shipped navigator: a 16 x 16 window with 4-node cells
// -> conv 16 + ReLU -> pool -> conv 32 + ReLU -> pool -> dense 64 ReLU -> 4 move scores, plus
// a learned weight on each move's change of the expected path length (move_features 1).
nn::NetworkSpec DefaultWindowSpec();

struct ImitationConfig {
  std::uint64_t seed = 1;  // Seeds scenarios, initial weights, mixing draws and batches.
  nn::NetworkSpec network = DefaultWindowSpec();
  // DAgger rounds: each plays episodes_per_round searches, adds every state it met with the
  // teacher's move to the data, then takes updates_per_round gradient steps on the data.
  int rounds = 40;
  int episodes_per_round = 64;
  // The share of moves the teacher makes (the rest the network makes), falling linearly
  // from the first round to the last: the network learns the states its own moves lead to.
  double teacher_share_first = 1.0;
  double teacher_share_last = 0.2;
  int updates_per_round = 400;
  // After those rounds, improve_rounds more whose labels come from the network itself
  // (approximate policy iteration): at each state met, every allowed move is scored by
  // rollout_samples simulated continuations, each from a source drawn from the search's own
  // posterior (its node by the node masses, uniform in the node's square, the node's
  // posterior mean intensity): the move, then up to rollout_horizon moves of the network,
  // counting the moves made and, where the source's node was not reached, the shortest path
  // left to it. The label is the move of the lowest mean (the same draws for every move);
  // the moves are the network's own, but for a share teacher_share_last of labels.
  int improve_rounds = 0;
  int rollout_samples = 8;
  int rollout_horizon = 12;
  int batch_size = 64;
  float learning_rate = 1e-3f;
  std::int64_t max_samples = 600000;  // The oldest go first past this many.
  double background_cps = 25.0;
  int steps_per_side = 8;  // Step limit of an episode: this many times the area's side.
  NavigatorScenarioOptions scenarios;
  // Greedy searches of the network and the teacher after every round, on scenarios of
  // their own stream; the kept model (best.rsqn) has the lowest mean search time.
  int validation_searches = 48;
  int threads = 2;  // Episodes in parallel.

  // Absent keys keep their defaults, unknown keys are errors.
  static absl::StatusOr<ImitationConfig> FromJson(const nlohmann::json& j);
  static absl::StatusOr<ImitationConfig> FromFile(const std::string& path);
  nlohmann::json ToJson() const;
  absl::Status Validate() const;
};

struct ImitationProgress {
  int round = 0;  // Rounds done.
  int rounds = 0;
  std::int64_t samples = 0;   // States in the data.
  std::int64_t episodes = 0;  // Played so far.
  std::int64_t updates = 0;
  double loss = 0.0;              // Mean cross-entropy of the round's updates.
  double accuracy = 0.0;          // Share of the round's new states where the network picks the
                                  // teacher's move (before the round's updates).
  double validation_steps = 0.0;  // The network's mean search time (failures at the limit).
  double validation_failures = 0.0;
  double teacher_steps = 0.0;  // The teacher's, on the same searches.
  double best_validation_steps = 0.0;
  double wall_seconds = 0.0;  // Over every run of this output folder.
  double eta_seconds = 0.0;
  bool done = false;
};

// The searches played by the run in `out_dir` at its checkpoint: where a resumed run goes on.
// NOT_FOUND without one, DATA_LOSS for one that is corrupt or not an imitation checkpoint.
absl::StatusOr<std::int64_t> ImitationCheckpointEpisodes(const std::string& out_dir);

// Files in out_dir: config.json, curve.csv (a row per round), data.bin (the states, a
// block per round), checkpoint.bin (weights, optimiser, round), last.rsqn, best.rsqn.
// A resumed run (options.resume) reads them and goes on from the round after the last
// one saved; a stopped run loses at most the round in progress.
class ImitationTrainer {
 public:
  struct Options {
    ImitationConfig config;
    std::string out_dir;
    bool resume = false;
    std::optional<nn::QNetwork> base;                    // Start from these weights (fine-tuning).
    std::shared_ptr<const ScenarioGenerator> scenarios;  // Default: config.scenarios.
    std::function<void(const ImitationProgress&)> progress;  // After every round.
    std::function<bool()> should_stop;  // Polled between episodes; stops with a checkpoint.
  };
  static absl::StatusOr<std::unique_ptr<ImitationTrainer>> Create(Options options);

  // Trains to config.rounds + config.improve_rounds. CANCELLED (after the last whole round's
  // checkpoint) when should_stop said so.
  absl::Status Run();

  const nn::QNetwork& network() const { return net_; }
  const ImitationProgress& progress() const { return progress_; }

  // The softmax cross-entropy over the allowed moves (allowed[a] != 0) of move scores `q`
  // against the teacher's move, and its gradient in dq (0 for moves not allowed).
  static float CrossEntropy(const float* q, const unsigned char* allowed, int teacher, float* dq);

 private:
  // One state met: the network input quantised to 0..255, the teacher's move, and the
  // moves allowed there (bit a = Move a stays on a free node).
  struct Sample {
    std::uint8_t teacher = 0;
    std::uint8_t allowed = 0;
    std::vector<std::uint8_t> planes;
    std::array<float, kNumMoves> features = {0, 0, 0, 0};  // DqnPolicy::MoveFeatures.
  };
  ImitationTrainer(Options options, nn::QNetwork net);
  // Plays episode `index` of the current round with teacher share `beta`, the network's
  // moves from `snapshot` (the weights at the round's start); the labels are bayes's, or the
  // rollouts' in an improvement round.
  void PlayEpisode(const std::shared_ptr<const nn::QNetwork>& snapshot, std::uint64_t index,
                   double beta, std::vector<Sample>* out, int* agreed) const;
  // The rollouts' move for `student` (of the search in `state`) on `env_area`.
  Move RolloutLabel(DqnPolicy& student, const SearchState& state, Rng& rng) const;
  bool Improving() const { return progress_.round >= config_.rounds; }
  // Adds `s` to the data, over the oldest once it holds config.max_samples.
  void Keep(Sample s);
  double Update(int updates);
  struct Validation {
    double steps = 0.0;
    double failures = 0.0;
  };
  Validation Validate(bool teacher) const;
  // Appends the states `played_round` added to data.bin, then writes the checkpoint (of
  // progress_.round rounds done) and last.rsqn.
  absl::Status SaveRound(const std::vector<Sample>& added, int played_round);
  absl::Status Load();

  Options options_;
  const ImitationConfig& config_;
  std::shared_ptr<const ScenarioGenerator> scenarios_;
  nn::QNetwork net_;
  nn::Adam adam_;
  std::vector<Sample> data_;
  std::int64_t next_slot_ = 0;  // Where the next sample goes once data_ is full.
  ImitationProgress progress_;
  std::optional<Validation> teacher_validation_;
};

}  // namespace radsearch::rl

#endif  // RADSEARCH_MODELS_RL_IMITATION_TRAINER_H_
