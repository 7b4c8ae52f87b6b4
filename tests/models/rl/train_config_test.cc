#include "models/rl/train_config.h"

#include <gtest/gtest.h>

namespace radsearch::rl {
namespace {

TEST(TrainConfigTest, DefaultsAreThePapersRecipe) {
  const TrainConfig c;
  EXPECT_DOUBLE_EQ(c.gamma, 0.9);
  EXPECT_EQ(c.batch_size, 32);
  EXPECT_FLOAT_EQ(c.learning_rate, 1e-3f);
  EXPECT_EQ(c.target_update_steps, 10);
  EXPECT_EQ(c.replay_capacity, 2500000);
  EXPECT_EQ(c.learning_starts, 1500);
  EXPECT_DOUBLE_EQ(c.epsilon_start, 1.0);
  EXPECT_DOUBLE_EQ(c.epsilon_end, 0.1);
  EXPECT_EQ(c.epsilon_decay_steps, 1000000);
  EXPECT_FLOAT_EQ(c.l2_scale, 0.1f);
  EXPECT_FLOAT_EQ(c.huber_delta, 1.0f);
  EXPECT_EQ(c.network.ToString(), "12x12x3 c8r p c16r d16s d8s d4");
  EXPECT_TRUE(c.Validate().ok());
}

TEST(TrainConfigTest, JsonOverridesAndRoundTrips) {
  absl::StatusOr<TrainConfig> c = TrainConfig::FromJson(nlohmann::json::parse(R"({
    "seed": 9, "n_step": 3, "mask_invalid_moves": true,
    "scenario": {"min_intensity_cps": 200, "log_uniform_intensity": true},
    "layouts": ["..........\n..........\n..........\n..........\n..........\n..........\n..........\n..........\n..........\n.........#\n"],
    "layout_share": 0.5
  })"));
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->seed, 9u);
  EXPECT_EQ(c->n_step, 3);
  EXPECT_TRUE(c->mask_invalid_moves);
  EXPECT_TRUE(c->scenario.log_uniform_intensity);
  EXPECT_DOUBLE_EQ(c->scenario.min_intensity_cps, 200.0);
  ASSERT_EQ(c->layouts.size(), 1u);
  EXPECT_TRUE(c->layouts[0].IsWall({9, 0}));
  absl::StatusOr<TrainConfig> back = TrainConfig::FromJson(c->ToJson());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->ToJson(), c->ToJson());
}

TEST(TrainConfigTest, RefusesUnknownKeysAndBadValues) {
  const char* kBad[] = {
      R"({"gama": 0.9})",
      R"({"scenario": {"widht": 10}})",
      R"({"gamma": 2})",
      R"({"batch_size": 0})",
      R"({"learning_starts": 3})",
      R"({"scenario": {"width": 20}})",
      R"({"layout_share": 0.5})",
      R"({"gamma": "high"})",
      R"({"network": {"input_channels": 2}})",
      R"({"network": {"input_channels": 6}})",
      R"([1, 2])",
  };
  for (const char* text : kBad) {
    EXPECT_FALSE(TrainConfig::FromJson(nlohmann::json::parse(text)).ok()) << text;
  }
  for (int planes : {3, 4, 5}) {
    const nlohmann::json j = {{"network", {{"input_channels", planes}}}};
    EXPECT_TRUE(TrainConfig::FromJson(j).ok()) << planes;
  }
  EXPECT_EQ(TrainConfig::FromFile("/nonexistent.json").status().code(),
            absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace radsearch::rl
