#include "models/policy/bayes_policy.h"

#include <gtest/gtest.h>

#include "models/eval/search_runner.h"
#include "models/sim/scenarios.h"

namespace radsearch {
namespace {

TEST(BayesPolicyTest, NeverWalksIntoWallsAndEscapesADeadEnd) {
  // The detector starts at the closed end of a corridor; the source is outside it.
  const Area area = *Area::FromLayoutText(
      "........\n"
      "........\n"
      ".######.\n"
      ".#....#.\n"
      ".#.####.\n"
      ".#......\n");
  BayesPolicy p({});
  SearchOptions o;
  o.estimate = false;
  o.env.max_steps = 100;
  absl::StatusOr<SearchRecord> r = RunSearch(area, {{5, 2}, {6.1, 5.2}, 1000, 3}, p, 1, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->found);
  for (const Measurement& m : r->path) EXPECT_TRUE(area.IsFree(m.position));
  EXPECT_LE(r->steps, 3 * r->oracle_steps);
}

TEST(BayesPolicyTest, ReachesSourcesOnTheTrapAreaWithoutTraining) {
  const Area trap2 = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/trap2.txt");
  const TestScenarios gen(trap2, {0, 0}, 1000.0);
  BayesPolicy p({});
  SearchOptions o;
  o.estimate = false;
  int found = 0;
  for (int i = 0; i < 20; ++i) {
    const Scenario sc = gen.Generate(i);
    absl::StatusOr<SearchRecord> r = RunSearch(sc.area, sc.spec, p, i, o);
    ASSERT_TRUE(r.ok());
    found += r->found ? 1 : 0;
  }
  EXPECT_EQ(found, 20);
}

TEST(BayesPolicyTest, FalseStopsAreRare) {
  // Over seeded searches, count the moves at which the stopping rule fires on a node that
  // is not the source's; its stated confidence is 95 %, so well under 5 % of its stops.
  const TestScenarios gen(Area::Empty(10, 10), {0, 0}, 500.0);
  SearchEnvOptions eo;
  int stops = 0;
  int false_stops = 0;
  for (int i = 0; i < 40; ++i) {
    const Scenario sc = gen.Generate(100 + i);
    SearchEnv env(eo);
    ASSERT_TRUE(env.Reset(sc.area, sc.spec).ok());
    BayesPolicy p({});
    ASSERT_TRUE(p.Reset(sc.area, {sc.spec.start, std::nullopt, 1}).ok());
    SearchState s(sc.area);
    ASSERT_TRUE(s.Observe(env.first_measurement()).ok());
    while (!env.done()) {
      if (p.SourceReached(s)) {
        ++stops;
        if (s.position() != env.source_node()) ++false_stops;
      }
      ASSERT_TRUE(s.Observe(env.Step(*p.NextMove(s)).measurement).ok());
    }
    if (p.SourceReached(s)) {
      ++stops;
      if (s.position() != env.source_node()) ++false_stops;
    }
  }
  EXPECT_GT(stops, 20);
  EXPECT_LE(false_stops, stops / 20);
}

TEST(SourcePosteriorTest, ConcentratesOnAKnownSource) {
  const Area area = Area::Empty(10, 10);
  const RadiationField field(area, {6.3, 2.2}, 1000.0, 25.0);
  SourcePosterior post(area, {});
  Rng rng(4);
  for (Cell c : area.FreeCells()) {
    post.Observe({c, static_cast<double>(std::poisson_distribution<int>(field.Rate(c))(rng)), 1.0});
  }
  EXPECT_GT(post.NodeMass()[area.Index({6, 2})], 0.95);
  const SourceEstimate e = post.Estimate();
  EXPECT_TRUE(e.has_signal);
  EXPECT_NEAR(e.position.x, 6.3, 0.15);
  EXPECT_NEAR(e.position.y, 2.2, 0.15);
  EXPECT_NEAR(e.intensity_cps / 1000.0, 1.0, 0.25);
}

TEST(SourcePosteriorTest, OccludedMeasurementsSayNothingAboutPositionsBehindTheWall) {
  // From (0, 0), every position right of the one-wall area's wall near the bottom is
  // hidden: however many counts are seen, their posterior ratios stay as they were.
  const Area area = OneWallArea();
  SourcePosterior post(area, {});
  const std::vector<double> before = post.NodeMass();
  post.Observe({{0, 0}, 60, 1.0});
  post.Observe({{0, 1}, 45, 1.0});
  const std::vector<double> after = post.NodeMass();
  const int a = area.Index({8, 1});
  const int b = area.Index({7, 2});
  EXPECT_NEAR(after[a] / after[b], before[a] / before[b], 1e-4);
  // While visible positions do change relative to hidden ones.
  const int c = area.Index({1, 1});
  EXPECT_GT(std::abs(after[c] / after[a] - before[c] / before[a]), 0.1);
}

}  // namespace
}  // namespace radsearch
