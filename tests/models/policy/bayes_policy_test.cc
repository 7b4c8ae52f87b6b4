#include "models/policy/bayes_policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "models/eval/search_runner.h"
#include "models/sim/node_visibility.h"
#include "models/sim/radiation_field.h"
#include "models/sim/scenarios.h"
#include "models/sim/shortest_paths.h"
#include "models/sim/site_layouts.h"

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
  int stopped = 0;
  for (int i = 0; i < 20; ++i) {
    const Scenario sc = gen.Generate(i);
    absl::StatusOr<SearchRecord> r = RunSearch(sc.area, sc.spec, p, i, o);
    ASSERT_TRUE(r.ok());
    found += r->found ? 1 : 0;
    // Every search ends by the stopping rule next to the source, on its node or beside it.
    stopped += r->stopped() ? 1 : 0;
    if (r->stopped()) {
      EXPECT_LT(r->final_distance, 1.2) << i;
    }
  }
  EXPECT_GE(found, 19);
  // Search 10's source lies 0.001 m from a border: the estimates put it either side of it, so
  // the rule never fires; the detector still stands on its node.
  EXPECT_GE(stopped, 19);
}

TEST(BayesPolicyTest, ASearchOnAnotherAreaUsesThatAreasWalls) {
  // One policy searches the empty area, then trap2: the second search is the one a fresh
  // policy makes (nothing of the first area's gains is kept for the second).
  const Area empty = Area::Empty(10, 10);
  const Area trap2 = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/trap2.txt");
  const EpisodeSpec on_trap2{{0, 0}, {2.2, 8.3}, 1000, 1};
  SearchOptions o;
  o.estimate = false;
  BayesPolicy reused({});
  ASSERT_TRUE(RunSearch(empty, {{0, 0}, {7.2, 6.3}, 1000, 1}, reused, 1, o).ok());
  absl::StatusOr<SearchRecord> second = RunSearch(trap2, on_trap2, reused, 2, o);
  BayesPolicy fresh({});
  absl::StatusOr<SearchRecord> alone = RunSearch(trap2, on_trap2, fresh, 2, o);
  ASSERT_TRUE(second.ok() && alone.ok());
  ASSERT_EQ(second->path.size(), alone->path.size());
  for (size_t k = 0; k < alone->path.size(); ++k) {
    EXPECT_EQ(second->path[k].position, alone->path[k].position);
    EXPECT_TRUE(trap2.IsFree(second->path[k].position));
  }
}

TEST(BayesPolicyTest, FalseStopsAreRare) {
  // Over seeded searches, count the moves at which the stopping rule fires with the source
  // farther than the reach radius (0.75 m); its stated confidence is 95 %, so well under
  // 5 % of its stops.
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
    auto count = [&] {
      if (!p.SourceReached(s)) return;
      ++stops;
      if (SquaredDistance(CenterOf(s.position()), sc.spec.source) > 0.75 * 0.75) ++false_stops;
    };
    while (!env.done()) {
      count();
      ASSERT_TRUE(s.Observe(env.Step(*p.NextMove(s)).measurement).ok());
    }
    count();
  }
  std::printf("bayes stopping rule: fired at %d moves, %d of them beyond reach\n", stops,
              false_stops);
  EXPECT_GT(stops, 20);
  EXPECT_LE(false_stops, stops / 20);
}

// A corridor two nodes wide, measured once at its middle (136 counts at (4, 0), background
// 25 cps): that cannot tell a source on the left from its mirror image on the right (nor,
// with the intensity unknown, how far either is).
class MirroredCorridorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(p.Reset(area, {{4, 0}, std::nullopt, 1}).ok());
    ASSERT_TRUE(s.Observe({{4, 0}, 136, 1.0}).ok());
  }
  const Area area = Area::Empty(9, 2);
  BayesPolicy p{{}};
  SearchState s{area};
};

TEST_F(MirroredCorridorTest, ExpectsLessSpreadWhereAMeasurementTellsMirrorSourcesApart) {
  // A second measurement at the same node cannot tell them apart either, one a step aside can.
  const double again = p.ExpectedSpread(s, {4, 0});
  const double aside = p.ExpectedSpread(s, {3, 0});
  EXPECT_GT(again, 1.5);
  EXPECT_LT(aside, 0.5 * again);
  EXPECT_NEAR(p.ExpectedSpread(s, {5, 0}), aside, 1e-6 * aside);
  // Once the source's node is certain there is nothing left to learn: counts of a
  // 1,000 cps source at (5.1, 0.1), on its node and both sides of it (measurements at one
  // node alone leave the distance to trade against the intensity).
  ASSERT_TRUE(s.Observe({{5, 0}, 50025, 1.0}).ok());
  ASSERT_TRUE(s.Observe({{6, 0}, 1245, 1.0}).ok());
  ASSERT_TRUE(s.Observe({{5, 0}, 50025, 1.0}).ok());
  ASSERT_TRUE(s.Observe({{4, 0}, 845, 1.0}).ok());
  EXPECT_LT(p.ExpectedSpread(s, {3, 0}), 0.05);
}

TEST_F(MirroredCorridorTest, LookingAheadTellsWhichWayToGoOn) {
  // L(n) is E[D(n, s)] plus what the next move is expected to lose. From (4, 1), on the
  // corridor's axis of symmetry, the counts cannot tell the mirror images apart; from
  // (3, 0) they can.
  auto loss = [&](Cell n) {
    const double lookahead = p.DistanceScore(s, n);  // Takes in s first.
    const ShortestPaths paths(area, n);
    const std::vector<double>& mass = p.posterior().NodeMass();
    double mean = 0.0;
    for (int i = 0; i < area.num_nodes(); ++i) mean += mass[i] * paths.Distance(area.CellAt(i));
    return lookahead - mean;
  };
  const double across = loss({4, 1});
  const double aside = loss({3, 0});
  std::printf("expected loss of the next move: %.3f after (4, 1), %.3f after (3, 0)\n", across,
              aside);
  EXPECT_GT(across, 0.3);
  EXPECT_GE(aside, -1e-9);
  EXPECT_LT(aside, 0.5 * across);
  EXPECT_NEAR(loss({5, 0}), aside, 1e-6);
}

TEST(BayesPolicyTest, AShutInNodeKeepsThePlainExpectedPath) {
  // (4, 4) is walled in: no move follows a move there, so its distance term is the plain
  // expected path, as without the look-ahead.
  const absl::StatusOr<Area> area = Area::FromWalls(7, 7, {{3, 4}, {5, 4}, {4, 3}, {4, 5}});
  ASSERT_TRUE(area.ok());
  SearchState s(*area);
  ASSERT_TRUE(s.Observe({{0, 0}, 40, 1.0}).ok());
  BayesPolicy::Options o;
  BayesPolicy ahead(o);
  o.lookahead = false;
  BayesPolicy plain(o);
  for (BayesPolicy* p : {&ahead, &plain})
    ASSERT_TRUE(p->Reset(*area, {{0, 0}, std::nullopt, 1}).ok());
  EXPECT_DOUBLE_EQ(ahead.DistanceScore(s, {4, 4}), plain.DistanceScore(s, {4, 4}));
  EXPECT_GT(ahead.DistanceScore(s, {1, 0}), plain.DistanceScore(s, {1, 0}));
}

TEST(BayesPolicyTest, LookingAheadAndSeekingInformationShortenWeakSourceSearches) {
  // 100 cps at 5 m is a sixth of the background: the rule (look-ahead and spread term)
  // against the plain distance rule (neither) on the same seeded sources.
  constexpr int kSearches = 300;
  const TestScenarios gen(Area::Empty(10, 10), {0, 0}, 100.0);
  auto mean_steps = [&](bool informed) {
    BayesPolicy::Options o;
    if (!informed) {
      o.lookahead = false;
      o.spread_weight = 0.0;
    }
    BayesPolicy p(o);
    SearchOptions so;
    so.estimate = false;
    double steps = 0.0;
    for (int i = 0; i < kSearches; ++i) {
      const Scenario sc = gen.Generate(DeriveSeed(5, i));
      absl::StatusOr<SearchRecord> r = RunSearch(sc.area, sc.spec, p, i, so);
      EXPECT_TRUE(r.ok());
      steps += r.ok() ? r->steps : 0;
    }
    return steps / kSearches;
  };
  const double plain = mean_steps(false);
  const double informed = mean_steps(true);
  EXPECT_LT(informed, plain - 0.3) << "plain " << plain << ", the rule " << informed;
}

TEST(BayesPolicyTest, TheDistanceScoreIsThePowerMeanOfThePathLength) {
  // Two measurements on one-wall leave the source's node spread over both sides of the wall.
  const Area area = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt");
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{3, 2}, 60, 1.0}).ok());
  ASSERT_TRUE(s.Observe({{4, 2}, 70, 1.0}).ok());
  for (double p : {1.0, 2.5}) {
    BayesPolicy::Options o;
    o.lookahead = false;
    o.distance_power = p;
    BayesPolicy policy(o);
    ASSERT_TRUE(policy.Reset(area, {{3, 2}, std::nullopt, 1}).ok());
    for (Cell from : {Cell{4, 2}, Cell{4, 6}, Cell{9, 0}}) {
      const ShortestPaths paths(area, from);
      const double mean = policy.DistanceScore(s, from);  // Takes in s first.
      const std::vector<double>& mass = policy.posterior().NodeMass();
      double sum = 0.0;
      double mean_length = 0.0;
      for (int i = 0; i < area.num_nodes(); ++i) {
        if (mass[i] == 0.0) continue;
        const int d = paths.Distance(area.CellAt(i));
        ASSERT_GE(d, 0);
        sum += mass[i] * std::pow(d, p);
        mean_length += mass[i] * d;
      }
      EXPECT_NEAR(mean, std::pow(sum, 1.0 / p), 1e-9 * mean)
          << p << " from " << from.x << "," << from.y;
      // A power mean above 1 exceeds the mean where the length is uncertain.
      if (p > 1.0) {
        EXPECT_GT(mean, mean_length + 0.1);
      }
    }
  }
}

TEST(BayesPolicyTest, AWeakSignalKeepsThePlainMeanDistance) {
  // Background counts only: the power mean would keep the detector between the candidates.
  const Area area = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt");
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{3, 2}, 25, 1.0}).ok());
  ASSERT_TRUE(s.Observe({{4, 2}, 24, 1.0}).ok());
  BayesPolicy::Options o;
  o.lookahead = false;
  o.distance_power = 2.5;
  // Sources up to 1e5 cps: two background counts then leave almost no expected signal at the
  // detector (with the default range up to 1e8 cps, the hypotheses of the strongest sources
  // far out of sight still add to it).
  o.posterior.max_intensity_cps = 1e5;
  o.posterior.intensity_levels = 24;
  BayesPolicy power(o);
  o.distance_power = 1.0;
  BayesPolicy mean(o);
  for (BayesPolicy* p : {&power, &mean})
    ASSERT_TRUE(p->Reset(area, {{3, 2}, std::nullopt, 1}).ok());
  for (Cell from : {Cell{4, 2}, Cell{4, 6}, Cell{9, 0}}) {
    EXPECT_DOUBLE_EQ(power.DistanceScore(s, from), mean.DistanceScore(s, from));
  }
  // With the limit at 0 any signal is enough.
  o.distance_power = 2.5;
  o.power_signal_ratio = 0.0;
  BayesPolicy always(o);
  ASSERT_TRUE(always.Reset(area, {{3, 2}, std::nullopt, 1}).ok());
  EXPECT_GT(always.DistanceScore(s, {4, 6}), mean.DistanceScore(s, {4, 6}) + 0.1);
}

TEST(BayesPolicyTest, TheWeightFollowsTheSignalAndWhatIsLeftToLearn) {
  // The corridor of MirroredCorridorTest, background 25 cps.
  const Area area = Area::Empty(9, 2);
  BayesPolicy::Options o;
  o.spread_weight = 0.5;
  o.strong_spread_weight = 0.2;
  {
    // 30 counts: no more signal than background.
    BayesPolicy p(o);
    ASSERT_TRUE(p.Reset(area, {{4, 0}, std::nullopt, 1}).ok());
    SearchState s(area);
    ASSERT_TRUE(s.Observe({{4, 0}, 30, 1.0}).ok());
    EXPECT_EQ(p.SpreadWeight(s), 0.5);
  }
  BayesPolicy p(o);
  ASSERT_TRUE(p.Reset(area, {{4, 0}, std::nullopt, 1}).ok());
  SearchState s(area);
  // A strong signal at one node: left or right, and how far, is still open.
  ASSERT_TRUE(s.Observe({{4, 0}, 845, 1.0}).ok());
  EXPECT_EQ(p.SpreadWeight(s), 0.2);
  // Measured on both sides of it (the 1,000 cps source at (5.1, 0.1)): pinned.
  ASSERT_TRUE(s.Observe({{5, 0}, 50025, 1.0}).ok());
  ASSERT_TRUE(s.Observe({{6, 0}, 1245, 1.0}).ok());
  EXPECT_EQ(p.SpreadWeight(s), 0.0);
  BayesPolicy::Options plain_options;
  plain_options.spread_weight = 0.0;
  BayesPolicy plain(plain_options);
  ASSERT_TRUE(plain.Reset(area, {{4, 0}, std::nullopt, 1}).ok());
  EXPECT_EQ(plain.SpreadWeight(s), 0.0);
}

TEST(BayesPolicyTest, AStrongSignalTurnsTheSpreadTermOff) {
  // At 50,000 cps the net signal exceeds the background everywhere on the area: without
  // the strong-signal weight the spread term is off and every move is that of the rule
  // without it (spread_weight 0).
  const TestScenarios gen(Area::Empty(10, 10), {0, 0}, 50000.0);
  BayesPolicy::Options plain_options;
  plain_options.spread_weight = 0.0;
  BayesPolicy plain(plain_options);
  BayesPolicy::Options informed_options;
  informed_options.strong_spread_weight = 0.0;
  BayesPolicy informed(informed_options);
  SearchOptions so;
  so.estimate = false;
  for (int i = 0; i < 10; ++i) {
    const Scenario sc = gen.Generate(DeriveSeed(6, i));
    absl::StatusOr<SearchRecord> a = RunSearch(sc.area, sc.spec, plain, i, so);
    absl::StatusOr<SearchRecord> b = RunSearch(sc.area, sc.spec, informed, i, so);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->path.size(), b->path.size());
    for (size_t k = 0; k < a->path.size(); ++k) EXPECT_EQ(a->path[k].position, b->path[k].position);
  }
}

// The bayes policy, told a background rate of its own instead of the search's.
class ToldBackground final : public Policy {
 public:
  explicit ToldBackground(double background_cps) : background_cps_(background_cps) {}
  std::string name() const override { return "bayes"; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override {
    SearchSetup told = setup;
    told.background_cps = background_cps_;
    return inner_.Reset(area, told);
  }
  std::optional<Move> NextMove(const SearchState& state) override { return inner_.NextMove(state); }

 private:
  double background_cps_;
  BayesPolicy inner_{{}};
};

TEST(BayesPolicyTest, ModelsTheSearchsBackground) {
  // 100 cps over 10 s where the background is 100 cps: no source within 1.5 m (one of
  // 10 cps at 1.5 m would add 4.4 cps, 1.4 standard deviations), where read against a
  // 25 cps background it is a source of 75 cps net at any distance.
  const Area area = Area::Empty(10, 10);
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{0, 0}, 1000.0, 10.0}).ok());
  auto near_mass = [&](double background_cps) {
    BayesPolicy p({});
    SearchSetup setup;
    setup.background_cps = background_cps;
    EXPECT_TRUE(p.Reset(area, setup).ok());
    EXPECT_TRUE(p.NextMove(s).has_value());
    return p.posterior().MassWithin({0.0, 0.0}, 1.5);
  };
  const double told_100 = near_mass(100.0);
  const double told_25 = near_mass(25.0);
  std::printf("P(source within 1.5 m) after 100 cps: %.4f told 100 cps, %.4f told 25 cps\n",
              told_100, told_25);
  EXPECT_LT(told_100, 0.5 * told_25);

  BayesPolicy p({});
  SearchSetup bad;
  bad.background_cps = 0.0;
  EXPECT_EQ(p.Reset(area, bad).code(), absl::StatusCode::kInvalidArgument);
}

TEST(BayesPolicyTest, AToldIntensitySettlesWhereTwoSpotsLeaveACircle) {
  // Noise-free counts of a 500 cps source at (1.2, 0.9), at (0, 0) and (1, 0): every point of
  // a circle through the nodes (1, 1), (2, 1), (2, 0) and (3, 0) fits them, each at its own
  // strength (500 to about 1,700 cps). Untold, the posterior favours the far side and the
  // rule goes right; told 450-550 cps, it goes up, to the source's node.
  const Area area = Area::Empty(10, 10);
  const Point source{1.2, 0.9};
  SearchState s(area);
  for (Cell c : {Cell{0, 0}, Cell{1, 0}}) {
    ASSERT_TRUE(s.Observe({c, 25.0 + 500.0 * InverseSquareGain(area, c, source), 1.0}).ok());
  }
  BayesPolicy::Options told_options;
  told_options.posterior.min_intensity_cps = 450.0;
  told_options.posterior.max_intensity_cps = 550.0;
  for (const bool told : {false, true}) {
    BayesPolicy p(told ? told_options : BayesPolicy::Options{});
    ASSERT_TRUE(p.Reset(area, {}).ok());
    const std::optional<Move> move = p.NextMove(s);
    const std::vector<double>& mass = p.posterior().NodeMass();
    const double on_source = mass[area.Index({1, 1})];
    const double far_side = mass[area.Index({3, 0})];
    std::printf("%s: P(node (1, 1)) %.3f, P(node (3, 0)) %.3f\n",
                told ? "told 450-550 cps" : "untold", on_source, far_side);
    ASSERT_TRUE(move.has_value());
    if (told) {
      EXPECT_GT(on_source, 0.99);
      EXPECT_EQ(Neighbor({1, 0}, *move), (Cell{1, 1}));
    } else {
      EXPECT_LT(on_source, 0.15);
      EXPECT_GT(far_side, 0.3);
      EXPECT_EQ(Neighbor({1, 0}, *move), (Cell{2, 0}));
    }
  }
}

TEST(BayesPolicyTest, SearchesFasterKnowingTheBackground) {
  // Searches over a 100 cps background: the policy that takes the search's background
  // against one that assumes the default 25 cps, on the same seeded sources.
  constexpr int kSearches = 100;
  const TestScenarios gen(Area::Empty(10, 10), {0, 0}, 1000.0);
  SearchOptions so;
  so.estimate = false;
  so.env.background_cps = 100.0;
  int found = 0;
  auto mean_ratio = [&](Policy& p) {
    found = 0;
    double steps = 0.0;
    double oracle = 0.0;
    for (int i = 0; i < kSearches; ++i) {
      const Scenario sc = gen.Generate(DeriveSeed(8, i));
      absl::StatusOr<SearchRecord> r = RunSearch(sc.area, sc.spec, p, i, so);
      EXPECT_TRUE(r.ok());
      if (!r.ok()) continue;
      if (!r->found) continue;  // A stop beside the source's node; counted below.
      ++found;
      steps += r->found_steps;
      oracle += r->oracle_steps;
    }
    return steps / oracle;
  };
  BayesPolicy knows({});
  ToldBackground assumes(25.0);
  const double right = mean_ratio(knows);
  EXPECT_GE(found, kSearches * 9 / 10);
  const double wrong = mean_ratio(assumes);
  std::printf("background 100 cps, 1000 cps sources: %.3fx the oracle (25 cps assumed: %.3fx)\n",
              right, wrong);
  EXPECT_LT(right, wrong - 0.1);
  EXPECT_LT(right, 1.4);
}

TEST(BayesPolicyTest, FindsSourcesInClosedRoomsOfABuildingFloor) {
  // Sources in rooms whose squares no node of the left corridor sees, 1000 cps from the
  // corner, step limit 8 x the side.
  const Area floor = *GenerateSite({SiteFamily::kBuildingFloor, 20, 20, 7});
  const NodeVisibility sight(floor);
  const ShortestPaths from_start(floor, {0, 0});
  std::vector<Cell> hidden;
  for (const Cell c : floor.FreeCells()) {
    bool seen = false;
    for (int y = 0; y < floor.height() && !seen; ++y) {
      for (int x = 0; x < 2 && !seen; ++x) {
        seen = floor.IsFree({x, y}) && sight.Sees(floor.Index({x, y}), floor.Index(c));
      }
    }
    if (!seen && from_start.Distance(c) >= 15) hidden.push_back(c);
  }
  ASSERT_GE(hidden.size(), 40u);
  BayesPolicy p({});
  SearchOptions o;
  o.estimate = false;
  o.env.max_steps = 160;
  for (size_t k = 0; k < 6; ++k) {
    const Cell c = hidden[k * hidden.size() / 6];
    absl::StatusOr<SearchRecord> r =
        RunSearch(floor, {{0, 0}, {c.x + 0.2, c.y - 0.1}, 1000.0, k}, p, k, o);
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_TRUE(r->found) << "source at node " << c.x << "," << c.y;
  }
}

TEST(BayesPolicyTest, TheTourWalksToTheRoomItCannotSeeIntoAndYieldsToASignal) {
  // A corridor along the bottom, a closed room above it with a door at x = 12. After
  // background counts at the corridor's left end, the target is a node that sees into the
  // room, and the moves head for it.
  const Area area = *Area::FromLayoutText(
      "#...............\n"
      "#...............\n"
      "#...............\n"
      "#...............\n"
      "#...............\n"
      "############.###\n"
      "................\n");
  BayesPolicy p({});
  ASSERT_TRUE(p.Reset(area, {{0, 0}, std::nullopt, 1}).ok());
  SearchState s(area);
  ASSERT_TRUE(s.Observe({{0, 0}, 25, 1.0}).ok());
  std::optional<Move> m = p.NextMove(s);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(*m, Move::kRight);
  ASSERT_TRUE(p.tour_target().has_value());
  EXPECT_GE(p.tour_target()->y, 1);  // In the door or the room beyond it.
  EXPECT_GE(p.tour_target()->x, 11);
  // Strong counts where it stands: the source is in sight, and the rule takes over.
  BayesPolicy q({});
  ASSERT_TRUE(q.Reset(area, {{0, 0}, std::nullopt, 1}).ok());
  SearchState loud(area);
  ASSERT_TRUE(loud.Observe({{0, 0}, 25, 1.0}).ok());
  ASSERT_TRUE(loud.Observe({{1, 0}, 900, 1.0}).ok());
  ASSERT_TRUE(q.NextMove(loud).has_value());
  EXPECT_FALSE(q.tour_target().has_value());
  // Without the tour there is never a target.
  BayesPolicy::Options off;
  off.tour = false;
  BayesPolicy plain(off);
  ASSERT_TRUE(plain.Reset(area, {{0, 0}, std::nullopt, 1}).ok());
  ASSERT_TRUE(plain.NextMove(s).has_value());
  EXPECT_FALSE(plain.tour_target().has_value());
  // Fresh, the two differ by the area's visibility matrix, which only the tour holds.
  BayesPolicy fresh_tour({});
  BayesPolicy fresh_plain(off);
  ASSERT_TRUE(fresh_tour.Reset(area, {{0, 0}, std::nullopt, 1}).ok());
  ASSERT_TRUE(fresh_plain.Reset(area, {{0, 0}, std::nullopt, 1}).ok());
  EXPECT_EQ(fresh_tour.MemoryBytes() - fresh_plain.MemoryBytes(),
            NodeVisibility::For(area)->MemoryBytes());
}

TEST(BayesPolicyTest, FindsSourcesFarStrongerThanTheOldRange) {
  // 1e6 and 1e7 cps, beyond the 1e5 cps the range once ended at, on the empty 10 x 10 area.
  const TestScenarios strong(Area::Empty(10, 10), {0, 0}, 1e7);
  const TestScenarios medium(Area::Empty(10, 10), {0, 0}, 1e6);
  BayesPolicy p({});
  SearchOptions o;
  o.estimate = false;
  for (const TestScenarios* gen : {&strong, &medium}) {
    int moves = 0;
    int shortest = 0;
    for (int i = 0; i < 10; ++i) {
      const Scenario sc = gen->Generate(100 + i);
      absl::StatusOr<SearchRecord> r = RunSearch(sc.area, sc.spec, p, i, o);
      ASSERT_TRUE(r.ok()) << r.status();
      EXPECT_TRUE(r->found) << i;
      moves += r->search_time();
      shortest += r->oracle_steps;
    }
    EXPECT_LE(moves, shortest + 10);  // At most one move lost per search on average.
  }
}

}  // namespace
}  // namespace radsearch
