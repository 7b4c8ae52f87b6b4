#include "models/eval/evaluator.h"

#include <gtest/gtest.h>

namespace radsearch {
namespace {

TEST(EvaluatorTest, SummarizeCountsFailuresAtTheirSteps) {
  const EvaluationSummary s =
      Summarize({{10, true, 5, 0.0}, {100, false, 7, -50.0}, {20, true, 9, 1.0}});
  EXPECT_EQ(s.episodes, 3);
  EXPECT_EQ(s.found, 2);
  EXPECT_DOUBLE_EQ(s.failure_rate, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.mean_steps, 130.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.mean_steps_found, 15.0);
  EXPECT_DOUBLE_EQ(s.mean_oracle_steps, 7.0);
}

TEST(EvaluatorTest, SummarizeAveragesEstimateErrorsOverSearchesWithASignal) {
  std::vector<EpisodeOutcome> o(4);
  o[0] = {10, true, 8, 0.0, true, true, 0.1, 0.3, 0.02};
  o[1] = {12, true, 8, 0.0, true, true, 0.3, 0.1, 0.06};
  o[2] = {100, false, 8, 0.0, true, false, 9.0, 9.0, 1.0};  // No signal: left out.
  o[3] = {9, true, 8, 0.0, false, false, 0.0, 0.0, 0.0};    // Not estimated.
  const EvaluationSummary s = Summarize(o);
  EXPECT_EQ(s.estimates, 3);
  EXPECT_EQ(s.estimates_with_signal, 2);
  EXPECT_NEAR(s.mean_error_x, 0.2, 1e-12);
  EXPECT_NEAR(s.mean_error_y, 0.2, 1e-12);
  EXPECT_NEAR(s.mean_error_intensity, 0.04, 1e-12);
  EXPECT_NEAR(s.failure_rate, 0.25, 1e-12);
}

TEST(EvaluatorTest, OracleMatchesItsOwnLowerBound) {
  TestScenarios scenarios(Area::Empty(10, 10), {0, 0}, 500.0);
  EvaluationOptions o;
  o.policy = "oracle";
  o.episodes = 300;
  absl::StatusOr<EvaluationSummary> s = Evaluate(scenarios, o);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->found, 300);
  EXPECT_DOUBLE_EQ(s->mean_steps, s->mean_oracle_steps);
  // Uniform sources on a 10 x 10 grid from the corner (start excluded): mean 9.09 moves.
  EXPECT_NEAR(s->mean_oracle_steps, 900.0 / 99.0, 0.6);
}

TEST(EvaluatorTest, SameSeedSameSourcesForEveryPolicyAndThreadCount) {
  TestScenarios scenarios(*Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt"), {0, 0},
                          1000.0);
  EvaluationOptions o;
  o.episodes = 40;
  o.seed = 77;
  o.policy = "oracle";
  o.threads = 1;
  const EvaluationSummary a = *Evaluate(scenarios, o);
  o.policy = "gradient";
  o.threads = 2;
  const EvaluationSummary b = *Evaluate(scenarios, o);
  const EvaluationSummary c = *Evaluate(scenarios, o);
  for (int i = 0; i < 40; ++i) {
    EXPECT_EQ(a.outcomes[i].oracle_steps, b.outcomes[i].oracle_steps);
    EXPECT_EQ(b.outcomes[i].steps, c.outcomes[i].steps);
  }
}

TEST(EvaluatorTest, ResultsDoNotDependOnThreadsOrRuns) {
  // Equal seeds give equal searches, whichever thread (and heap layout) runs them.
  TestScenarios scenarios(*Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt"), {0, 0},
                          500.0);
  for (const char* policy : {"gradient", "bayes"}) {
    EvaluationOptions o;
    o.policy = policy;
    o.episodes = 24;
    o.seed = 5;
    o.threads = 1;
    const EvaluationSummary a = *Evaluate(scenarios, o);
    o.threads = 2;
    const std::vector<float> shift(12345, 1.0f);  // Moves later allocations.
    const EvaluationSummary b = *Evaluate(scenarios, o);
    for (int i = 0; i < o.episodes; ++i) {
      EXPECT_EQ(a.outcomes[i].steps, b.outcomes[i].steps) << policy << " episode " << i;
    }
  }
}

TEST(EvaluatorTest, ReportsProgressAndErrors) {
  TestScenarios scenarios(Area::Empty(10, 10), {0, 0}, 500.0);
  EvaluationOptions o;
  o.episodes = 10;
  int last = -1;
  o.progress = [&](int done, int total) {
    EXPECT_EQ(total, 10);
    last = done;
  };
  ASSERT_TRUE(Evaluate(scenarios, o).ok());
  EXPECT_EQ(last, 10);
  o.policy = "nope";
  EXPECT_EQ(Evaluate(scenarios, o).status().code(), absl::StatusCode::kNotFound);
  o.policy = "oracle";
  o.episodes = 0;
  EXPECT_FALSE(Evaluate(scenarios, o).ok());
}

}  // namespace
}  // namespace radsearch
