#include "models/rl/double_dqn_trainer.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "models/eval/search_runner.h"
#include "models/nn/model_file.h"
#include "models/policy/dqn_policy.h"
#include "tests/support/scratch_dir.h"

namespace radsearch::rl {
namespace {

TEST(DoubleDqnTargetsTest, OnlineNetworkPicksTargetNetworkValues) {
  // Sample 0: online prefers action 2, whose target value is 5 (the target's own max is 9).
  // Sample 1: terminal (discount 0): the return alone.
  const float online[8] = {0, 1, 3, 2, 7, 1, 0, 0};
  const float target[8] = {9, 0, 5, 1, 4, 4, 4, 4};
  const float returns[2] = {0.5f, -1.5f};
  const float discounts[2] = {0.9f, 0.0f};
  float y[2];
  DoubleDqnTrainer::DoubleDqnTargets(online, target, returns, discounts, nullptr, 2, y);
  EXPECT_FLOAT_EQ(y[0], 0.5f + 0.9f * 5.0f);
  EXPECT_FLOAT_EQ(y[1], -1.5f);
  // With move masking the online argmax skips disallowed moves: action 3 (target 1).
  const unsigned char allowed[8] = {1, 1, 0, 1, 1, 1, 1, 1};
  DoubleDqnTrainer::DoubleDqnTargets(online, target, returns, discounts, allowed, 2, y);
  EXPECT_FLOAT_EQ(y[0], 0.5f + 0.9f * 1.0f);
}

TEST(DoubleDqnTargetsTest, AllowedMovesReadTheMapPlane) {
  SearchState s(*Area::FromLayoutText("...\n.#.\n...\n"));
  ASSERT_TRUE(s.Observe({{1, 0}, 10, 1}).ok());
  std::vector<float> in(3 * 5 * 5);
  s.WriteNetworkInput(in.data());
  unsigned char allowed[4];
  DoubleDqnTrainer::AllowedMoves(in.data(), 5, 5, allowed);
  EXPECT_EQ(allowed[static_cast<int>(Move::kUp)], 0);    // Wall.
  EXPECT_EQ(allowed[static_cast<int>(Move::kDown)], 0);  // Border.
  EXPECT_EQ(allowed[static_cast<int>(Move::kLeft)], 1);
  EXPECT_EQ(allowed[static_cast<int>(Move::kRight)], 1);
}

// A 6-node corridor with the source at its right end: the optimal policy always moves
// right, taking 5 - x moves from node x.
class CorridorScenarios final : public ScenarioGenerator {
 public:
  Scenario Generate(std::uint64_t seed) const override {
    Rng rng = MakeRng(seed);
    Scenario s{area, {}, std::nullopt};
    s.spec.start = {UniformInt(rng, 0, 4), 0};
    s.spec.source = {5.0, 0.0};
    s.spec.intensity_cps = 2000;
    s.spec.seed = seed;
    return s;
  }
  Area area = *Area::FromLayoutText("######\n......\n");
};

TrainConfig CorridorConfig() {
  TrainConfig c;
  c.seed = 3;
  c.episodes = 400;
  c.network.input_width = 8;
  c.network.input_height = 4;
  c.network.convs = {{4, nn::Activation::kRelu, false}};
  c.network.dense = {{16, nn::Activation::kSigmoid}};
  c.scenario.width = 6;
  c.scenario.height = 2;
  c.batch_size = 16;
  c.learning_rate = 3e-3f;
  c.l2_scale = 0.0f;
  c.replay_capacity = 20000;
  c.learning_starts = 100;
  c.epsilon_decay_steps = 1500;
  c.epsilon_end = 0.05;
  c.target_update_steps = 50;
  c.mask_invalid_moves = true;
  c.max_steps = 30;
  c.eval_every_episodes = 50;
  c.eval_episodes = 5;
  c.validate_every_episodes = 100;
  c.validation_searches = 10;
  c.checkpoint_every_episodes = 100;
  c.threads = 2;
  return c;
}

class TrainerTest : public ::testing::Test {
 protected:
  DoubleDqnTrainer::Options Options() {
    DoubleDqnTrainer::Options o;
    o.config = CorridorConfig();
    o.out_dir = scratch_.str();
    o.scenarios = std::make_shared<CorridorScenarios>();
    return o;
  }
  radsearch::testing::ScratchDir scratch_;
};

class TrainerPlanesTest : public TrainerTest, public ::testing::WithParamInterface<int> {};

// With each input the trainer can build: the paper's planes, + log rate, + source plane.
TEST_P(TrainerPlanesTest, LearnsTheCorridorToOptimal) {
  DoubleDqnTrainer::Options options = Options();
  options.config.network.input_channels = GetParam();
  absl::StatusOr<std::unique_ptr<DoubleDqnTrainer>> t = DoubleDqnTrainer::Create(options);
  ASSERT_TRUE(t.ok()) << t.status();
  ASSERT_TRUE((*t)->Run().ok());
  absl::StatusOr<nn::QNetwork> best = nn::LoadModel((scratch_.path() / "best.rsqn").string());
  ASSERT_TRUE(best.ok()) << best.status();
  DqnPolicy policy(std::make_shared<const nn::QNetwork>(*best));
  const CorridorScenarios corridor;
  SearchOptions o;
  o.estimate = false;
  o.env.max_steps = 30;
  for (int x = 0; x < 5; ++x) {
    absl::StatusOr<SearchRecord> r =
        RunSearch(corridor.area, {{x, 0}, {5, 0}, 2000, 1}, policy, 1, o);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->steps, 5 - x) << "from x = " << x;
  }
  for (const char* f :
       {"config.json", "curve.csv", "checkpoint.bin", "last.rsqn", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(scratch_.path() / f)) << f;
  }
  EXPECT_TRUE((*t)->progress().done);
  EXPECT_EQ((*t)->progress().episode, 400);
}

INSTANTIATE_TEST_SUITE_P(Planes, TrainerPlanesTest, ::testing::Values(3, 4, 5));

TEST_F(TrainerTest, StopsWithACheckpointAndResumes) {
  DoubleDqnTrainer::Options o = Options();
  o.config.episodes = 120;
  int polls = 0;
  o.should_stop = [&polls] { return ++polls > 60; };
  absl::StatusOr<std::unique_ptr<DoubleDqnTrainer>> t = DoubleDqnTrainer::Create(o);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ((*t)->Run().code(), absl::StatusCode::kCancelled);
  const std::int64_t updates = (*t)->progress().updates;
  EXPECT_GT(updates, 0);
  const nn::FloatVector params = (*t)->online().params();

  DoubleDqnTrainer::Options r = Options();
  r.config.episodes = 120;
  r.resume = true;
  absl::StatusOr<std::unique_ptr<DoubleDqnTrainer>> resumed = DoubleDqnTrainer::Create(r);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ((*resumed)->progress().episode, 60);
  EXPECT_EQ((*resumed)->progress().updates, updates);
  EXPECT_EQ((*resumed)->online().params(), params);
  ASSERT_TRUE((*resumed)->Run().ok());
  EXPECT_EQ((*resumed)->progress().episode, 120);

  // A different recipe cannot resume this run.
  DoubleDqnTrainer::Options other = Options();
  other.config.gamma = 0.5;
  other.resume = true;
  EXPECT_EQ(DoubleDqnTrainer::Create(other).status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(TrainerTest, UpdateLowersTheLossOnAFixedBatch) {
  absl::StatusOr<std::unique_ptr<DoubleDqnTrainer>> t = DoubleDqnTrainer::Create(Options());
  ASSERT_TRUE(t.ok());
  ReplayBuffer replay(1000);
  const CorridorScenarios corridor;
  SearchEnv env;
  Rng rng(5);
  for (int e = 0; e < 20; ++e) {
    const Scenario sc = corridor.Generate(e);
    ASSERT_TRUE(env.Reset(sc.area, sc.spec).ok());
    replay.BeginEpisode(sc.area, env.first_measurement());
    while (!env.done()) {
      const int a = rng() % 2 ? 3 : 2;
      const StepResult r = env.Step(static_cast<Move>(a));
      replay.Add(a, static_cast<float>(r.reward), r.measurement, env.found());
    }
  }
  TransitionBatch batch;
  replay.Sample(rng, 16, 1, 0.9, {8, 4}, &batch);
  const float first = (*t)->Update(batch);
  float last = first;
  for (int i = 0; i < 200; ++i) last = (*t)->Update(batch);
  EXPECT_LT(last, 0.5f * first);
}

}  // namespace
}  // namespace radsearch::rl
