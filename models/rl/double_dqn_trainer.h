// Double DQN training of the search Q-network (paper appendix B, Algorithm A1).
#ifndef RADSEARCH_MODELS_RL_DOUBLE_DQN_TRAINER_H_
#define RADSEARCH_MODELS_RL_DOUBLE_DQN_TRAINER_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/estimate/source_plane.h"
#include "models/nn/adam.h"
#include "models/nn/q_network.h"
#include "models/rl/epsilon_schedule.h"
#include "models/rl/replay_buffer.h"
#include "models/rl/train_config.h"
#include "models/rl/worker_pool.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"

namespace radsearch::rl {

// The paper's checkpoint test: episodes at a small epsilon.
struct EvalStats {
  double mean_reward = 0.0;
  double min_reward = 0.0;
  double max_reward = 0.0;
};

// Greedy searches on the fixed validation set; the kept model has the lowest mean_steps.
struct ValidationStats {
  int searches = 0;
  double mean_steps = 0.0;  // Failures counted at the step limit.
  double failure_rate = 0.0;
  double mean_oracle_steps = 0.0;
};

struct TrainProgress {
  std::int64_t episode = 0;  // Episodes done.
  std::int64_t total_episodes = 0;
  std::int64_t env_steps = 0;
  std::int64_t updates = 0;
  std::int64_t replay_size = 0;
  double epsilon = 1.0;
  double loss = 0.0;  // Moving average of the Huber loss.
  double episodes_per_second = 0.0;
  double steps_per_second = 0.0;
  double eta_seconds = 0.0;
  double wall_seconds = 0.0;  // Training time over all runs of this output folder.
  std::optional<EvalStats> eval;
  std::optional<ValidationStats> validation;
  double best_validation_steps = std::numeric_limits<double>::infinity();
  bool done = false;
};

// Runs the training loop of Algorithm A1 with a TrainConfig. Each environment step acts
// epsilon-greedily with the online network, stores the transition, and (after
// learning_starts) takes one gradient step on a uniformly sampled batch with the double-DQN
// target r + gamma * Q_target(s', argmax_a Q_online(s', a)); the target network copies the
// online one every target_update_steps. The batch of each gradient step is split over
// `threads` learner threads (data parallel: each computes the gradient of its part, the
// parts are summed in a fixed order), which changes nothing in the algorithm: the result
// for a seed does not depend on timing.
//
// The episode the checkpoint in `out_dir` was taken at: what a resumed run starts from.
// NOT_FOUND without one, DATA_LOSS for one that is corrupt.
absl::StatusOr<std::int64_t> CheckpointEpisode(const std::string& out_dir);

// Files in out_dir: config.json, curve.csv (one row per evaluation), checkpoint.bin (all
// training state but the replay contents), best.rsqn (lowest validation search time),
// last.rsqn, summary.json. Not thread-safe; Run() once.
class DoubleDqnTrainer {
 public:
  struct Options {
    TrainConfig config;
    std::string out_dir;
    bool resume = false;               // Continue from out_dir/checkpoint.bin.
    std::optional<nn::QNetwork> base;  // Start from these weights (fine-tuning).
    // Training scenarios; default: the config's distribution (and layouts mix).
    std::shared_ptr<const ScenarioGenerator> scenarios;
    std::function<void(const TrainProgress&)> progress;  // Every progress_seconds, and at the end.
    double progress_seconds = 1.0;
    std::function<bool()> should_stop;  // Polled between episodes; stops with a checkpoint.
  };

  static absl::StatusOr<std::unique_ptr<DoubleDqnTrainer>> Create(Options options);

  // Trains until config.episodes. Returns CANCELLED (after writing a checkpoint) when
  // should_stop said so.
  absl::Status Run();

  // One gradient step on a ready batch; returns the mean Huber loss.
  float Update(const TransitionBatch& batch);

  // One gradient step as Run takes it: config.batch_size records drawn from `replay` with
  // `rng`, their states rebuilt on the learner threads. Returns the mean Huber loss, or
  // nullopt (no step) when the replay has fewer sampleable transitions than a batch.
  std::optional<float> UpdateFromReplay(const ReplayBuffer& replay, Rng& rng);

  // Double-DQN targets: a* = argmax over the allowed moves of online_next_q (allowed[i*4+a]
  // != 0; all moves when `allowed` is null), y = returns + discounts * target_next_q[a*].
  static void DoubleDqnTargets(const float* online_next_q, const float* target_next_q,
                               const float* returns, const float* discounts,
                               const unsigned char* allowed, int batch, float* targets);

  // The moves from the detector's node that stay on free nodes, read from a network input
  // (the map plane), as 4 flags indexed by Move.
  static void AllowedMoves(const float* input, int width, int height, unsigned char* allowed);

  ValidationStats Validate() const;
  EvalStats EvaluateEpsilon(std::uint64_t seed) const;

  nn::QNetwork& online() { return online_; }
  const nn::QNetwork& target() const { return target_; }
  void SyncTarget() { target_.params() = online_.params(); }
  const TrainProgress& progress() const { return progress_; }

 private:
  explicit DoubleDqnTrainer(Options options, nn::QNetwork online);
  // `source` is the SourcePlane::Values of the state (null when the network has no
  // source plane).
  int Act(const SearchState& state, const std::uint8_t* source, double epsilon, Rng& rng) const;
  bool WithSourcePlane() const { return config_.network.input_channels == SourcePlane::kPlanes; }
  // The source plane of `state` from `plane` (brought up to date), or null without one.
  const std::uint8_t* SourceValues(SourcePlane* plane, const SearchState& state) const;
  NetworkInputShape InputShape() const {
    return {config_.network.input_width, config_.network.input_height,
            config_.network.input_channels};
  }
  // A gradient step on batch_, or on `records` of `replay` rebuilt into batch_ in parallel.
  float Learn(const ReplayBuffer* replay, const std::vector<std::int64_t>* records);
  absl::Status SaveCheckpoint() const;
  absl::Status LoadCheckpoint();
  absl::Status WriteCurveHeader(bool keep_rows_up_to_episode) const;
  void AppendCurve(const EvalStats& e, const std::optional<ValidationStats>& v) const;
  absl::Status WriteSummary() const;

  Options options_;
  const TrainConfig& config_;
  std::shared_ptr<const ScenarioGenerator> scenarios_;
  nn::QNetwork online_;
  nn::QNetwork target_;
  nn::Adam adam_;
  EpsilonSchedule epsilon_;
  ReplayBuffer replay_;
  WorkerPool pool_;
  std::vector<std::int64_t> records_;
  TransitionBatch batch_;
  struct Worker {
    nn::QNetwork::Workspace next_online, next_target, current;
    nn::FloatVector grads, dq, targets;
    std::vector<unsigned char> allowed;
    std::unique_ptr<SearchState> scratch;
    double loss = 0.0;
  };
  std::vector<Worker> workers_;
  mutable nn::QNetwork::Workspace act_ws_;
  mutable nn::FloatVector act_input_;
  nn::FloatVector best_params_;
  TrainProgress progress_;
};

}  // namespace radsearch::rl

#endif  // RADSEARCH_MODELS_RL_DOUBLE_DQN_TRAINER_H_
