// Helpers shared by the tests of the store, trainer and planner: a scratch folder, a copy
// of the shipped model store, and a fine-tuning recipe small enough for a test.
#ifndef RADSEARCH_TESTS_SUPPORT_TEST_STORE_H_
#define RADSEARCH_TESTS_SUPPORT_TEST_STORE_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "models/policy/policy_registry.h"
#include "models/rl/train_config.h"

namespace radsearch::testing {

// A fresh folder named after the running test; removed when the object goes.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("radsearch_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  std::string str() const { return path_.string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Copies the shipped store (models/pretrained) to `dir` unless `dir` exists; returns `dir`.
inline std::string CopyShippedStore(const std::string& dir) {
  if (!std::filesystem::exists(dir)) {
    std::filesystem::copy(PretrainedStoreDir(), dir, std::filesystem::copy_options::recursive);
  }
  return dir;
}

// A fine-tune that runs in a second or two: a few dozen episodes with small buffers and
// small evaluations.
inline rl::TrainConfig TinyRecipe() {
  rl::TrainConfig c;
  c.seed = 3;
  c.episodes = 40;
  c.n_step = 3;
  c.train_every_steps = 4;
  c.mask_invalid_moves = true;
  c.replay_capacity = 20000;
  c.learning_starts = 200;
  c.epsilon_start = 0.2;
  c.epsilon_end = 0.05;
  c.epsilon_decay_steps = 2000;
  c.layout_share = 0.5;
  c.eval_every_episodes = 10;
  c.eval_episodes = 3;
  c.validate_every_episodes = 20;
  c.validation_searches = 5;
  c.checkpoint_every_episodes = 10;
  c.threads = 1;
  return c;
}

}  // namespace radsearch::testing

#endif  // RADSEARCH_TESTS_SUPPORT_TEST_STORE_H_
