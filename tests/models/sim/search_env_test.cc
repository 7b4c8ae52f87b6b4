#include "models/sim/search_env.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/sim/search_state.h"

namespace radsearch {
namespace {

class SearchEnvTest : public ::testing::Test {
 protected:
  Area empty_ = Area::Empty(10, 10);
  Area one_wall_ = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt");
};

TEST_F(SearchEnvTest, PoissonMeanAndVarianceMatchLambda) {
  // Detector at (0, 0), source at (3, 4): lambda = 25 + 1000 / 25 = 65 cps; dwell 2 s.
  SearchEnvOptions o;
  o.dwell_seconds = 2.0;
  SearchEnv env(o);
  constexpr int kDraws = 4000;
  double sum = 0.0;
  double sum2 = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    ASSERT_TRUE(
        env.Reset(empty_, {{0, 0}, {3.0, 4.0}, 1000.0, static_cast<std::uint64_t>(i)}).ok());
    const double c = env.first_measurement().counts;
    EXPECT_EQ(env.first_measurement().dwell_seconds, 2.0);
    sum += c;
    sum2 += c * c;
  }
  const double mean = sum / kDraws;
  const double var = sum2 / kDraws - mean * mean;
  // Standard error of the mean is sqrt(130 / 4000) = 0.18; allow 5 of them.
  EXPECT_NEAR(mean, 130.0, 0.9);
  EXPECT_NEAR(var / 130.0, 1.0, 0.1);
}

TEST_F(SearchEnvTest, RewardSignFollowsShortestPathDistance) {
  SearchEnv env;
  ASSERT_TRUE(env.Reset(one_wall_, {{4, 0}, {6.1, 0.2}, 1000.0, 1}).ok());
  // Going right runs into the wall: fails, stays, still measures, -1.5.
  StepResult r = env.Step(Move::kRight);
  EXPECT_FALSE(r.moved);
  EXPECT_EQ(env.position(), (Cell{4, 0}));
  EXPECT_EQ(r.measurement.position, (Cell{4, 0}));
  EXPECT_EQ(r.reward, kRewardNotCloser);
  EXPECT_EQ(env.steps(), 1);
  // Up is closer around the wall.
  r = env.Step(Move::kUp);
  EXPECT_TRUE(r.moved);
  EXPECT_EQ(r.reward, kRewardCloser);
  // Left is farther.
  r = env.Step(Move::kLeft);
  EXPECT_EQ(r.reward, kRewardNotCloser);
  // Down off the border at y = 0 after going back: fails.
  ASSERT_TRUE(env.Reset(empty_, {{0, 0}, {5, 5}, 1000.0, 1}).ok());
  r = env.Step(Move::kDown);
  EXPECT_FALSE(r.moved);
  EXPECT_EQ(r.reward, kRewardNotCloser);
}

TEST_F(SearchEnvTest, EndsOnTheSourceNode) {
  SearchEnv env;
  ASSERT_TRUE(env.Reset(empty_, {{0, 0}, {1.3, -0.2}, 1000.0, 1}).ok());
  EXPECT_EQ(env.source_node(), (Cell{1, 0}));
  StepResult r = env.Step(Move::kRight);
  EXPECT_TRUE(r.done);
  EXPECT_TRUE(env.found());
  EXPECT_EQ(env.steps(), 1);
}

TEST_F(SearchEnvTest, EndsAtTheStepLimit) {
  SearchEnvOptions o;
  o.max_steps = 5;
  SearchEnv env(o);
  ASSERT_TRUE(env.Reset(empty_, {{0, 0}, {9, 9}, 1000.0, 1}).ok());
  for (int i = 0; i < 5; ++i) {
    EXPECT_FALSE(env.done());
    env.Step(i % 2 ? Move::kLeft : Move::kRight);
  }
  EXPECT_TRUE(env.done());
  EXPECT_FALSE(env.found());
}

TEST_F(SearchEnvTest, CanRunPastTheSourceWhenAsked) {
  SearchEnvOptions o;
  o.end_at_source = false;
  SearchEnv env(o);
  ASSERT_TRUE(env.Reset(empty_, {{0, 0}, {1, 0}, 1000.0, 1}).ok());
  env.Step(Move::kRight);
  EXPECT_TRUE(env.found());
  EXPECT_FALSE(env.done());
}

TEST_F(SearchEnvTest, SameSeedSameCounts) {
  SearchEnv a;
  SearchEnv b;
  ASSERT_TRUE(a.Reset(empty_, {{0, 0}, {5, 5}, 3000.0, 42}).ok());
  ASSERT_TRUE(b.Reset(empty_, {{0, 0}, {5, 5}, 3000.0, 42}).ok());
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(a.Step(Move::kUp).measurement.counts, b.Step(Move::kUp).measurement.counts);
  }
}

TEST_F(SearchEnvTest, RefusesBadEpisodes) {
  SearchEnv env;
  EXPECT_FALSE(env.Reset(one_wall_, {{5, 0}, {1, 1}, 1000.0, 1}).ok());    // Start on a wall.
  EXPECT_FALSE(env.Reset(one_wall_, {{0, 0}, {5.2, 1}, 1000.0, 1}).ok());  // Source in a wall.
  EXPECT_FALSE(env.Reset(empty_, {{0, 0}, {9.6, 1}, 1000.0, 1}).ok());     // Off the area.
  EXPECT_FALSE(env.Reset(empty_, {{0, 0}, {1, 1}, -5.0, 1}).ok());         // Negative I.
  EXPECT_FALSE(env.Reset(empty_, {{0, 0}, {NAN, 1}, 100.0, 1}).ok());
  const Area split = *Area::FromLayoutText("...\n###\n...\n");
  EXPECT_FALSE(env.Reset(split, {{0, 0}, {0, 2}, 100.0, 1}).ok());     // Cut off.
  EXPECT_TRUE(env.Reset(empty_, {{0, 0}, {-0.3, 4}, 100.0, 1}).ok());  // Negative x is on the area.
}

// The strongest source modelled, 1e7 cps, gives 1e9 cps next to it, which a search takes in;
// a stronger one is refused before the search, naming the limit.
TEST_F(SearchEnvTest, TheStrongestSourceIsMeasurableAndAStrongerOneRefused) {
  SearchEnvOptions o;
  o.end_at_source = false;
  SearchEnv env(o);
  EpisodeSpec spec{{0, 0}, {1.03, 0.02}, kMaxSourceIntensityCps, 3};
  ASSERT_TRUE(env.Reset(empty_, spec).ok());
  SearchState state(empty_);
  ASSERT_TRUE(state.Observe(env.first_measurement()).ok());
  const Measurement next_to_it = env.Step(Move::kRight).measurement;  // 0.04 m away.
  EXPECT_GT(next_to_it.counts, 0.99e9);
  EXPECT_TRUE(state.Observe(next_to_it).ok());
  spec.intensity_cps = 1.5e7;
  const absl::Status refused = env.Reset(empty_, spec);
  EXPECT_TRUE(absl::IsInvalidArgument(refused)) << refused;
  EXPECT_NE(refused.message().find("intensity 1.5e+07 cps is above the 1e+07 cps"),
            std::string::npos)
      << refused;
}

}  // namespace
}  // namespace radsearch
