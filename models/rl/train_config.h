// Every hyperparameter of double-DQN training, with the paper's recipe as the defaults.
#ifndef RADSEARCH_MODELS_RL_TRAIN_CONFIG_H_
#define RADSEARCH_MODELS_RL_TRAIN_CONFIG_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/nn/network_spec.h"
#include "models/sim/area.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"

namespace radsearch::rl {

struct TrainConfig {
  std::uint64_t seed = 1;           // Seeds everything: scenarios, init, exploration, sampling.
  std::int64_t episodes = 1000000;  // Training episodes (the paper: 1,000,000).

  // Learner (paper appendix B).
  double gamma = 0.9;
  int batch_size = 32;
  float learning_rate = 1e-3f;  // Adam, TensorFlow defaults below.
  float adam_beta1 = 0.9f;
  float adam_beta2 = 0.999f;
  float adam_epsilon = 1e-8f;
  float huber_delta = 1.0f;
  float l2_scale = 0.1f;         // On the dense weights.
  int target_update_steps = 10;  // Copy online -> target every this many env steps.
  int train_every_steps = 1;     // One gradient step per this many env steps.
  int n_step = 1;                // n-step double-DQN targets (1 = the paper).
  // Act and take target argmaxes only over moves that stay on free nodes (not the
  // paper's recipe, where a move into a wall fails and costs the step).
  bool mask_invalid_moves = false;
  std::int64_t replay_capacity = 2500000;
  std::int64_t learning_starts = 1500;
  double epsilon_start = 1.0;
  double epsilon_end = 0.1;
  std::int64_t epsilon_decay_steps = 1000000;

  // Environment.
  int max_steps = 100;
  double background_cps = 25.0;
  double dwell_seconds = 1.0;
  TrainingScenarioOptions scenario;  // The training distribution.
  // Layouts mixed into training (fine-tuning): a share `layout_share` of the episodes
  // use one of these areas (uniformly), with a uniform start and source and the
  // scenario's intensity range.
  std::vector<Area> layouts;
  double layout_share = 0.0;

  nn::NetworkSpec network;  // The authors' network by default.

  // Monitoring (paper 3.1): every eval_every_episodes, eval_episodes episodes at
  // eval_epsilon; every validate_every_episodes the fixed validation searches, greedy,
  // which pick the kept model (lowest mean search time).
  int eval_every_episodes = 100;
  int eval_episodes = 30;
  double eval_epsilon = 0.05;
  int validate_every_episodes = 1000;
  int validation_searches = 100;  // Per validation set (see trainer).
  double validation_intensity_cps = 500.0;
  std::int64_t checkpoint_every_episodes = 2000;
  int threads = 2;  // Learner threads (data-parallel over the batch).

  // Parses a JSON object; absent keys keep their defaults, unknown keys are errors.
  static absl::StatusOr<TrainConfig> FromJson(const nlohmann::json& j);
  static absl::StatusOr<TrainConfig> FromFile(const std::string& path);
  nlohmann::json ToJson() const;
  absl::Status Validate() const;
  // The environment these episodes run in (the paper's end-at-source rule).
  SearchEnvOptions EnvOptions() const;
};

}  // namespace radsearch::rl

#endif  // RADSEARCH_MODELS_RL_TRAIN_CONFIG_H_
