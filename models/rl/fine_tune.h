// Fine-tuning a published model on new wall layouts and publishing the result: the work
// of a trainer job, usable in-process by the tools as well.
#ifndef RADSEARCH_MODELS_RL_FINE_TUNE_H_
#define RADSEARCH_MODELS_RL_FINE_TUNE_H_

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/rl/double_dqn_trainer.h"
#include "models/rl/imitation_trainer.h"
#include "models/rl/train_config.h"
#include "models/sim/area.h"
#include "models/store/model_store.h"

namespace radsearch::rl {

// The fine-tuning recipe (models/rl/configs/finetune-trap2.json without its layout): half
// of the episodes on the submitted layouts, half from the base training distribution so
// the model does not forget; n-step targets; little exploration.
TrainConfig FineTuneRecipe();

// The recipe of a detector-window base (nn::InputView::kDetectorWindow), which fine-tunes by
// imitation of bayes (ImitationTrainer) with the base's architecture: 70 % of the searches on
// the submitted layouts, the rest from the base's site families on sides of 10 to 32 so that
// it does not forget; rounds of 16 searches, the network making half of the moves at first and 80 %
// at the end. FineTuneOptions::episodes is the number of searches played.
ImitationConfig WindowFineTuneRecipe();

// A recipe from a training-config JSON file (radsearch-train --config format) without
// "layouts": each job brings its own. INVALID_ARGUMENT for a bad file or one with layouts.
absl::StatusOr<TrainConfig> FineTuneRecipeFromFile(const std::string& path);

// The most episodes one fine-tune may ask for (about 40 h on 2 cores, at 6,000 in 88 s).
inline constexpr std::int64_t kMaxFineTuneEpisodes = 10000000;

struct FineTuneOptions {
  std::string store_dir;   // Where the base model lives and the result is published.
  std::string base_model;  // A model in the store.
  int base_version = 0;    // 0 = newest valid.
  // At least one; each must fit the base network's input (any area up to 64 x 64 for a
  // detector-window base, at most its input less the border for a whole-area one).
  std::vector<Area> layouts;
  std::int64_t episodes = 6000;
  std::uint64_t seed = 0;    // 0 = the recipe's.
  std::string output_model;  // Empty = base_model.
  std::string work_dir;      // Training files (checkpoint.bin, curve.csv, ...).
  bool resume = false;       // Continue from work_dir/checkpoint.bin.
  std::string job_id;        // Recorded in the published metadata ("job_id").
  // Who asked for it, and their role: recorded as "published_by": {"name", "role"}; the
  // planner chooses a version by its layouts only when the role is operator or admin.
  std::string published_by;
  std::string publisher_role;
  TrainConfig recipe = FineTuneRecipe();                   // Whole-area bases.
  ImitationConfig window_recipe = WindowFineTuneRecipe();  // Detector-window bases.
  int threads = 2;
  // Base vs fine-tuned vs bayes: this many greedy searches per layout (uniform start and
  // source at eval_intensity_cps, seed 1), plus the empty 10 x 10 area from (0, 0) to show
  // what the model kept.
  int eval_searches = 100;
  double eval_intensity_cps = 1000.0;
  std::function<void(const TrainProgress&)> progress;
  std::function<bool()> should_stop;  // CANCELLED (with a checkpoint) when it says so.
  // Called once training and evaluation are done, before the publish: an error stops the job
  // there (trainers that share a queue take the right to publish a job here, so that two
  // workers of one job cannot both publish). Null: publish.
  std::function<absl::Status()> claim_publish;
};

struct FineTuneResult {
  ModelVersion published;
  // [{"layout", "hash", "base": {...}, "tuned": {...}, "bayes": {...}}, ...]
  nlohmann::json evaluation;
  double training_seconds = 0.0;
};

// Validates the options (INVALID_ARGUMENT / NOT_FOUND), trains, evaluates and publishes
// the best model (by the trainer's validation) as the next version of output_model,
// tagged with the layouts' hashes ("layout_hashes") and carrying the evaluation. A job
// publishes once: where the store holds a version of job_id already, that one is the result.
absl::StatusOr<FineTuneResult> FineTune(const FineTuneOptions& options);

// The episodes a fine-tune in `work_dir` had done at its checkpoint (a double-DQN or an
// imitation one): NOT_FOUND without one, DATA_LOSS for one that is corrupt.
absl::StatusOr<std::int64_t> FineTuneCheckpointEpisode(const std::string& work_dir);

// The recipe of detector-window bases from an imitation config JSON file (radsearch-train
// --imitation --config format) without scenario layouts: each job brings its own.
absl::StatusOr<ImitationConfig> WindowFineTuneRecipeFromFile(const std::string& path);

// The input view of the options' base model (NOT_FOUND / DATA_LOSS as FineTune).
absl::StatusOr<nn::InputView> BaseView(const FineTuneOptions& options);

// Checks what FineTune would refuse, without training.
absl::Status ValidateFineTune(const FineTuneOptions& options);

// The version of `store` that job `job_id` published, if any (a trainer restarted after
// publishing but before recording it).
std::optional<ModelVersion> FindPublishedByJob(const ModelStore& store, const std::string& job_id);

}  // namespace radsearch::rl

#endif  // RADSEARCH_MODELS_RL_FINE_TUNE_H_
