#include "models/eval/evaluator.h"

#include <gtest/gtest.h>

#include "models/sim/random.h"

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

TEST(EvaluatorTest, ExtraMovesAreAveragedPerSourceNode) {
  const Area area = *Area::FromLayoutText("...\n.#.\n...\n");
  std::vector<EpisodeOutcome> o(4);
  o[0] = {10, true, 4, 0.0};
  o[0].source_node = {2, 2};
  o[1] = {6, true, 4, 0.0};
  o[1].source_node = {2, 2};
  o[2] = {100, false, 3, 0.0};  // A failure counts at the steps it took.
  o[2].source_node = {0, 1};
  o[3] = {1, true, 1, 0.0};
  o[3].source_node = {1, 0};
  const NodeExtraMoves m = ExtraMovesBySourceNode(area, o);
  ASSERT_EQ(m.searches.size(), 9u);
  ASSERT_EQ(m.mean_extra.size(), 9u);
  EXPECT_EQ(m.searches[area.Index({2, 2})], 2);
  EXPECT_DOUBLE_EQ(m.mean_extra[area.Index({2, 2})], 4.0);  // (6 + 2) / 2
  EXPECT_EQ(m.searches[area.Index({0, 1})], 1);
  EXPECT_DOUBLE_EQ(m.mean_extra[area.Index({0, 1})], 97.0);
  EXPECT_EQ(m.searches[area.Index({1, 0})], 1);
  EXPECT_DOUBLE_EQ(m.mean_extra[area.Index({1, 0})], 0.0);
  EXPECT_EQ(m.searches[area.Index({0, 0})], 0);
  EXPECT_EQ(m.searches[area.Index({1, 1})], 0);  // The wall.
}

TEST(EvaluatorTest, EverySearchRecordsItsSourcesNode) {
  const Area area = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt");
  TestScenarios scenarios(area, {0, 0}, 1000.0);
  EvaluationOptions o;
  o.policy = "oracle";
  o.episodes = 200;
  o.seed = 3;
  const EvaluationSummary s = *Evaluate(scenarios, o);
  std::vector<EpisodeOutcome> found;
  for (const EpisodeOutcome& e : s.outcomes) {
    if (e.found) found.push_back(e);
  }
  EXPECT_GT(found.size(), 180u);
  const NodeExtraMoves m = ExtraMovesBySourceNode(area, found);
  int searches = 0;
  int nodes = 0;
  for (int i = 0; i < area.num_nodes(); ++i) {
    searches += m.searches[i];
    if (m.searches[i] == 0) continue;
    ++nodes;
    EXPECT_TRUE(area.IsFree(area.CellAt(i)));
    EXPECT_NE(area.CellAt(i), (Cell{0, 0}));  // Never the start.
    EXPECT_DOUBLE_EQ(m.mean_extra[i], 0.0);   // The oracle walks shortest paths.
  }
  EXPECT_EQ(searches, static_cast<int>(found.size()));
  EXPECT_GT(nodes, 50);  // Sources spread over the area's 93 candidate nodes.
  for (int i = 0; i < 200; ++i) {
    const Scenario sc = scenarios.Generate(DeriveSeed(3, static_cast<std::uint64_t>(i)));
    EXPECT_EQ(s.outcomes[i].source_node, NearestNode(sc.spec.source)) << i;
  }
}

TEST(EvaluatorTest, OracleMatchesItsOwnLowerBound) {
  TestScenarios scenarios(Area::Empty(10, 10), {0, 0}, 500.0);
  EvaluationOptions o;
  o.policy = "oracle";
  o.episodes = 300;
  absl::StatusOr<EvaluationSummary> s = Evaluate(scenarios, o);
  ASSERT_TRUE(s.ok()) << s.status();
  // The stopping rule may end a search next to the source's node (a wrong stop): a failure.
  EXPECT_GE(s->found, 270);
  for (const EpisodeOutcome& e : s->outcomes) {
    if (e.found) {
      EXPECT_EQ(e.steps, e.oracle_steps);  // Found on a shortest path.
    } else {
      EXPECT_EQ(e.steps, 100);  // A failure counts at the step limit.
      EXPECT_TRUE(e.stopped && !e.stopped_on_source);
      EXPECT_LT(e.stop_distance, 1.2);
    }
  }
  EXPECT_GE(s->wrong_stops, s->episodes - s->found);  // Every failure above is a wrong stop.
  // Uniform sources on a 10 x 10 grid from the corner (start excluded): mean 9.09 moves.
  EXPECT_NEAR(s->mean_oracle_steps, 900.0 / 99.0, 0.6);
}

// One scene whose background is its own: 400 cps and no source.
class LoudScene final : public ScenarioGenerator {
 public:
  Scenario Generate(std::uint64_t seed) const override {
    return {Area::Empty(6, 6), {{0, 0}, {5.0, 5.0}, 0.0, seed}, 400.0};
  }
};

TEST(EvaluatorTest, AScenesOwnBackgroundIsSimulatedAndTold) {
  // With b = 400 cps simulated and told, no count looks like a source and the estimate
  // finds none; simulated at 400 but told the evaluator's 25, every count would.
  EvaluationOptions o;
  o.policy = "uniform2";
  o.episodes = 4;
  o.search.estimate = true;
  o.search.env.max_steps = 10;
  absl::StatusOr<EvaluationSummary> s = Evaluate(LoudScene(), o);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->estimates_with_signal, 0);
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
