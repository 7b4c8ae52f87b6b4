#include "models/rl/imitation_trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "models/nn/model_file.h"
#include "models/policy/detector_window.h"
#include "models/sim/shortest_paths.h"
#include "tests/support/scratch_dir.h"

namespace radsearch::rl {
namespace {

ImitationConfig Tiny() {
  ImitationConfig c;
  c.rounds = 3;
  c.episodes_per_round = 4;
  c.updates_per_round = 20;
  c.batch_size = 16;
  c.validation_searches = 4;
  c.scenarios.sizes = {8, 12};
  c.network.convs = {{4, nn::Activation::kRelu, true}, {4, nn::Activation::kRelu, true}};
  c.network.dense = {{8, nn::Activation::kRelu}};
  return c;
}

TEST(ImitationTrainerTest, CrossEntropyHasTheSoftmaxGradientOverAllowedMoves) {
  const float q[4] = {1.0f, 2.0f, 0.5f, 30.0f};
  const unsigned char allowed[4] = {1, 1, 1, 0};  // The large score is not allowed.
  float dq[4];
  const float loss = ImitationTrainer::CrossEntropy(q, allowed, 0, dq);
  const double z = std::exp(1.0) + std::exp(2.0) + std::exp(0.5);
  EXPECT_NEAR(loss, std::log(z) - 1.0, 1e-5);
  EXPECT_NEAR(dq[0], std::exp(1.0) / z - 1.0, 1e-5);
  EXPECT_NEAR(dq[1], std::exp(2.0) / z, 1e-5);
  EXPECT_EQ(dq[3], 0.0f);
  // Numerical check of one component.
  float q2[4] = {1.0f, 2.0f + 1e-3f, 0.5f, 30.0f};
  float unused[4];
  const float up = ImitationTrainer::CrossEntropy(q2, allowed, 0, unused);
  EXPECT_NEAR((up - loss) / 1e-3f, dq[1], 1e-2);
}

TEST(ImitationTrainerTest, ScenariosAreSeededSearchableAndOnTheSizesAsked) {
  NavigatorScenarioOptions o;
  o.sizes = {10, 40};
  o.families = {"floor", "paper"};
  const auto gen = *NavigatorScenarios::Create(o);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const Scenario a = gen->Generate(seed);
    const Scenario b = gen->Generate(seed);
    EXPECT_EQ(a.area, b.area);
    EXPECT_EQ(a.spec.source.x, b.spec.source.x);
    EXPECT_TRUE(a.area.width() == 10 || a.area.width() == 40);
    EXPECT_TRUE(ValidateEpisode(a.area, a.spec).ok());
    EXPECT_GE(a.spec.intensity_cps, o.min_intensity_cps);
    EXPECT_LE(a.spec.intensity_cps, o.max_intensity_cps);
    const ShortestPaths paths(a.area, a.spec.start);
    EXPECT_NE(paths.Distance(NearestNode(a.spec.source)), ShortestPaths::kUnreachable);
  }
  o.families = {"maze"};
  EXPECT_FALSE(NavigatorScenarios::Create(o).ok());
  o.families = {"open"};
  o.sizes = {65};
  EXPECT_FALSE(NavigatorScenarios::Create(o).ok());
}

TEST(ImitationTrainerTest, ConfigJsonRoundTripsAndRefusesUnknownKeys) {
  ImitationConfig c = Tiny();
  c.scenarios.layouts = {Area::Empty(5, 5)};
  c.scenarios.layout_share = 0.5;
  const absl::StatusOr<ImitationConfig> back = ImitationConfig::FromJson(c.ToJson());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->ToJson(), c.ToJson());
  nlohmann::json j = c.ToJson();
  j["scenarios"]["typo"] = 1;
  EXPECT_FALSE(ImitationConfig::FromJson(j).ok());
  nlohmann::json whole = c.ToJson();
  whole["network"]["view"] = "whole_area";
  const absl::StatusOr<ImitationConfig> refused = ImitationConfig::FromJson(whole);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("detector_window"), std::string::npos);
}

TEST(ImitationTrainerTest, TrainsToAModelFileAndAResumedRunEndsWhereAWholeOneDoes) {
  testing::ScratchDir dir;
  ImitationTrainer::Options o;
  o.config = Tiny();
  o.out_dir = (dir.path() / "whole").string();
  auto whole = *ImitationTrainer::Create(o);
  ASSERT_TRUE(whole->Run().ok());
  EXPECT_EQ(whole->progress().round, 3);
  EXPECT_GT(whole->progress().samples, 0);
  const absl::StatusOr<nn::QNetwork> best = nn::LoadModel(o.out_dir + "/best.rsqn");
  ASSERT_TRUE(best.ok()) << best.status();
  EXPECT_EQ(best->spec().view, nn::InputView::kDetectorWindow);

  // Stopped during its second round, then resumed.
  o.out_dir = (dir.path() / "parts").string();
  bool stop = false;
  o.progress = [&stop](const ImitationProgress& p) { stop = p.round >= 1; };
  o.should_stop = [&stop] { return stop; };
  EXPECT_EQ((*ImitationTrainer::Create(o))->Run().code(), absl::StatusCode::kCancelled);
  o.progress = nullptr;
  o.should_stop = nullptr;
  o.resume = true;
  auto resumed = *ImitationTrainer::Create(o);
  EXPECT_EQ(resumed->progress().round, 1);
  ASSERT_TRUE(resumed->Run().ok());
  EXPECT_EQ(resumed->progress().samples, whole->progress().samples);
  EXPECT_EQ(resumed->network().params(), whole->network().params());
}

TEST(ImitationTrainerTest, ImprovementRoundsLabelByRolloutsOfTheNetworkItself) {
  testing::ScratchDir dir;
  ImitationTrainer::Options o;
  o.config = Tiny();
  o.config.rounds = 2;
  o.config.improve_rounds = 2;
  o.config.rollout_samples = 4;
  o.config.rollout_horizon = 6;
  o.out_dir = dir.path().string();
  auto t = *ImitationTrainer::Create(o);
  ASSERT_TRUE(t->Run().ok());
  EXPECT_EQ(t->progress().round, 4);
  EXPECT_EQ(t->progress().rounds, 4);
  EXPECT_GT(t->progress().samples, 0);
  const absl::StatusOr<ImitationConfig> back = ImitationConfig::FromJson(o.config.ToJson());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->improve_rounds, 2);
  EXPECT_EQ(back->rollout_horizon, 6);
}

TEST(ImitationTrainerTest, ImitationLearnsTheTeachersMovesOnASmallArea) {
  testing::ScratchDir dir;
  ImitationTrainer::Options o;
  o.config = Tiny();
  o.config.rounds = 6;
  o.config.episodes_per_round = 8;
  o.config.updates_per_round = 150;
  o.config.validation_searches = 0;
  o.config.scenarios.sizes = {8};
  o.config.scenarios.families = {"open"};
  o.out_dir = dir.path().string();
  auto t = *ImitationTrainer::Create(o);
  ASSERT_TRUE(t->Run().ok());
  // On the states of its last round, before that round's updates, it picked the teacher's
  // move most of the time (a random network agrees on about a third).
  EXPECT_GT(t->progress().accuracy, 0.5);
}

}  // namespace
}  // namespace radsearch::rl
