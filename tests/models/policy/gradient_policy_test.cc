#include "models/policy/gradient_policy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "models/eval/evaluator.h"

namespace radsearch {
namespace {

TEST(GradientPolicyTest, GradientDefinition) {
  const Area area = *Area::FromLayoutText("....\n....\n....\n");
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{0, 1}, 50, 1}).ok());
  ASSERT_TRUE(s.Observe({{1, 1}, 100, 1}).ok());
  // At (1,1): max is 100, so m(1,1) = 1 and m(0,1) = 0.5.
  std::array<double, kNumMoves> g = GradientPolicy::Gradients(s);
  EXPECT_DOUBLE_EQ(g[static_cast<int>(Move::kLeft)], -0.5);  // Visited neighbour.
  EXPECT_DOUBLE_EQ(g[static_cast<int>(Move::kRight)], 0.5);  // Slope behind, continued.
  EXPECT_DOUBLE_EQ(g[static_cast<int>(Move::kUp)], 0.0);     // No information.
  EXPECT_DOUBLE_EQ(g[static_cast<int>(Move::kDown)], 0.0);
  ASSERT_TRUE(s.Observe({{0, 1}, 50, 1}).ok());
  g = GradientPolicy::Gradients(s);
  EXPECT_TRUE(std::isnan(g[static_cast<int>(Move::kLeft)]));  // Border: not a candidate.
}

TEST(GradientPolicyTest, NeverWalksIntoWallsAndPicksTheSteepestWhenColdLimit) {
  const Area area = *Area::FromLayoutText("#..\n...\n...\n");
  GradientPolicy p({0.001});
  ASSERT_TRUE(p.Reset(area, {{0, 1}, std::nullopt, 3}).ok());
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{1, 1}, 10, 1}).ok());
  ASSERT_TRUE(s.Observe({{0, 1}, 40, 1}).ok());
  for (int i = 0; i < 50; ++i) {
    const std::optional<Move> m = p.NextMove(s);
    ASSERT_TRUE(m.has_value());
    EXPECT_TRUE(area.IsFree(Neighbor(s.position(), *m)));
    // Left is the border, up a wall; right falls (-0.75); down is unknown (0): down wins.
    EXPECT_EQ(*m, Move::kDown);
  }
}

TEST(GradientPolicyTest, PaperTemperatureByArea) {
  GradientPolicy p({});
  ASSERT_TRUE(p.Reset(Area::Empty(10, 10), {}).ok());
  EXPECT_DOUBLE_EQ(p.q(), 0.16);
  ASSERT_TRUE(p.Reset(*Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt"), {}).ok());
  EXPECT_DOUBLE_EQ(p.q(), 0.35);
}

TEST(GradientPolicyTest, ReachesAStrongSourceOnTheEmptyAreaInMostSeeds) {
  TestScenarios scenarios(Area::Empty(10, 10), {0, 0}, 1000.0);
  EvaluationOptions o;
  o.policy = "gradient";
  o.episodes = 100;
  o.seed = 2019;
  absl::StatusOr<EvaluationSummary> s = Evaluate(scenarios, o);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_GE(s->found, 80);
}

}  // namespace
}  // namespace radsearch
