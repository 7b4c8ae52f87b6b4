// Helpers shared by the tests of the store, trainer and planner: a copy of the shipped model
// store and a fine-tuning recipe small enough for a test (and, from scratch_dir.h, a scratch
// folder).
#ifndef RADSEARCH_TESTS_SUPPORT_TEST_STORE_H_
#define RADSEARCH_TESTS_SUPPORT_TEST_STORE_H_

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "models/policy/policy_registry.h"
#include "models/rl/fine_tune.h"
#include "models/rl/train_config.h"
#include "models/store/model_store.h"
#include "tests/support/scratch_dir.h"

namespace radsearch::testing {

// Puts into the store `dir` (unless it holds `name` already) the shipped model `name` (the
// newest version in models/pretrained, with its metadata) as its version 1, so that tests do
// not depend on how many versions ship; returns `dir`.
inline std::string ShippedStoreCopy(const std::string& dir,
                                    const std::string& name = kDefaultModelName) {
  if (!std::filesystem::exists(std::filesystem::path(dir) / name)) {
    const ModelStore shipped(PretrainedStoreDir());
    const absl::StatusOr<ModelVersion> newest = shipped.Find(name);
    EXPECT_TRUE(newest.ok()) << newest.status();
    if (!newest.ok()) return dir;
    const absl::StatusOr<nn::QNetwork> net = shipped.Load(*newest);
    EXPECT_TRUE(net.ok()) << net.status();
    if (!net.ok()) return dir;
    const absl::StatusOr<ModelVersion> v = ModelStore(dir).Publish(name, *net, newest->metadata);
    EXPECT_TRUE(v.ok()) << v.status();
  }
  return dir;
}

// The imitation fine-tune of detector-window bases, small enough for a test: rounds of 4
// searches with a few updates, the general share on 8 x 8 open areas, 2 validation searches.
inline rl::ImitationConfig TinyWindowRecipe() {
  rl::ImitationConfig c = rl::WindowFineTuneRecipe();
  c.seed = 3;
  c.episodes_per_round = 4;
  c.updates_per_round = 10;
  c.batch_size = 16;
  c.validation_searches = 2;
  c.scenarios.sizes = {8};
  c.scenarios.families = {"open"};
  c.threads = 1;
  return c;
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
