#include "models/session/search_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "models/policy/bayes_policy.h"
#include "models/policy/dqn_policy.h"
#include "models/policy/policy_registry.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"
#include "models/sim/site_layouts.h"

namespace radsearch {
namespace {

constexpr Cell kStart{0, 0};
const Point kSource{6.2, 3.3};

std::unique_ptr<Policy> Make(const std::string& name) {
  absl::StatusOr<std::unique_ptr<Policy>> p = PolicyRegistry::Global().Create(name);
  EXPECT_TRUE(p.ok()) << p.status();
  return p.ok() ? *std::move(p) : nullptr;
}

SearchSessionOptions At(Cell start, int max_steps = 100) {
  SearchSessionOptions o;
  o.start = start;
  o.max_steps = max_steps;
  o.seed = 7;
  return o;
}

// Plays `session` against a simulated source until it ends; returns the last guidance.
Guidance Play(SearchSession& session, const EpisodeSpec& spec, int max_steps = 100) {
  SearchEnvOptions eo;
  eo.end_at_source = false;
  eo.max_steps = max_steps;
  SearchEnv env(eo);
  EXPECT_TRUE(env.Reset(session.state().area(), spec).ok());
  absl::StatusOr<Guidance> g = session.Observe(env.first_measurement());
  while (g.ok() && g->next_move) g = session.Observe(env.Step(*g->next_move).measurement);
  EXPECT_TRUE(g.ok()) << g.status();
  return g.ok() ? *g : Guidance{};
}

TEST(SearchSessionTest, RefusesAStartThatIsNotFreeAndBadNumbers) {
  const Area area = *Area::FromLayoutText("#.\n..\n");  // The top row is y = 1.
  ASSERT_FALSE(area.IsFree({0, 1}));
  EXPECT_TRUE(absl::IsInvalidArgument(
      SearchSession::Create(area, Make("bayes"), At({0, 1})).status()));  // A wall.
  EXPECT_TRUE(absl::IsInvalidArgument(
      SearchSession::Create(area, Make("bayes"), At({5, 0})).status()));  // Off the area.
  SearchSessionOptions o = At({0, 0});
  o.background_cps = 0.0;
  EXPECT_TRUE(absl::IsInvalidArgument(SearchSession::Create(area, Make("bayes"), o).status()));
  o = At({0, 0}, -1);
  EXPECT_TRUE(absl::IsInvalidArgument(SearchSession::Create(area, Make("bayes"), o).status()));
  o = At({0, 0});
  o.stop_probability = 0.0;
  EXPECT_TRUE(absl::IsInvalidArgument(SearchSession::Create(area, Make("bayes"), o).status()));
  EXPECT_TRUE(absl::IsInvalidArgument(
      SearchSession::Create(area, std::unique_ptr<Policy>(), At({0, 0})).status()));
}

TEST(SearchSessionTest, PassesOnThePolicysResetError) {
  // The oracle needs the true source, which a live session never has.
  EXPECT_TRUE(absl::IsFailedPrecondition(
      SearchSession::Create(Area::Empty(10, 10), Make("oracle"), At(kStart)).status()));
}

TEST(SearchSessionTest, TheFirstMeasurementMustBeAtTheStartAndABadOneChangesNothing) {
  auto s = *SearchSession::Create(Area::Empty(10, 10), Make("bayes"), At(kStart));
  EXPECT_TRUE(absl::IsInvalidArgument(s->Observe({{1, 0}, 30.0, 1.0}).status()));
  EXPECT_FALSE(s->state().started());
  ASSERT_TRUE(s->Observe({kStart, 30.0, 1.0}).ok());
  EXPECT_TRUE(absl::IsInvalidArgument(s->Observe({{5, 5}, 30.0, 1.0}).status()));  // No move.
  EXPECT_TRUE(absl::IsInvalidArgument(s->Observe({{1, 0}, -1.0, 1.0}).status()));
  EXPECT_EQ(s->state().steps(), 0);
}

TEST(SearchSessionTest, StopsWhereTheStoppingRuleFiresNextToTheSource) {
  auto s = *SearchSession::Create(Area::Empty(10, 10), Make("bayes"), At(kStart));
  const Guidance g = Play(*s, {kStart, kSource, 1000.0, 3});
  EXPECT_EQ(g.end, SearchEnd::kSourceReached);
  EXPECT_TRUE(g.source_reached);
  EXPECT_GE(g.source_probability, kDefaultStopProbability);
  EXPECT_FALSE(g.next_move.has_value());
  EXPECT_EQ(s->end(), SearchEnd::kSourceReached);
  EXPECT_EQ(s->state().position(), NearestNode(kSource));
  ASSERT_TRUE(g.estimate.has_signal);
  EXPECT_NEAR(g.estimate.position.x, kSource.x, 0.5);
  EXPECT_NEAR(g.estimate.position.y, kSource.y, 0.5);
  // An ended search takes no more measurements.
  EXPECT_TRUE(absl::IsFailedPrecondition(s->Observe(s->state().history().back()).status()));
}

TEST(SearchSessionTest, AHigherStopProbabilityStopsNoEarlier) {
  SearchSessionOptions strict = At(kStart);
  strict.stop_probability = 0.999;
  auto a = *SearchSession::Create(Area::Empty(10, 10), Make("bayes"), At(kStart));
  auto b = *SearchSession::Create(Area::Empty(10, 10), Make("bayes"), strict);
  const Guidance ga = Play(*a, {kStart, kSource, 1000.0, 3});
  const Guidance gb = Play(*b, {kStart, kSource, 1000.0, 3});
  EXPECT_GE(gb.steps, ga.steps);
  // The same moves up to the earlier stop: the rule changes only when the search ends.
  for (int i = 0; i <= ga.steps; ++i) {
    EXPECT_EQ(a->state().history()[i].position, b->state().history()[i].position) << i;
  }
}

TEST(SearchSessionTest, EndsAtTheStepLimit) {
  auto s = *SearchSession::Create(Area::Empty(10, 10), Make("bayes"), At(kStart, 3));
  const Guidance g = Play(*s, {kStart, {9.0, 9.0}, 0.0, 3});  // No source to see.
  EXPECT_EQ(g.end, SearchEnd::kStepLimit);
  EXPECT_EQ(g.steps, 3);
  EXPECT_FALSE(g.source_reached);
}

TEST(SearchSessionTest, EndsWhenAFixedScanHasFinished) {
  auto s = *SearchSession::Create(Area::Empty(10, 10), Make("uniform1"), At(kStart, 1000));
  const Guidance g = Play(*s, {kStart, {9.0, 9.0}, 0.0, 3}, 1000);
  EXPECT_EQ(g.end, SearchEnd::kPolicyFinished);
  EXPECT_EQ(std::string(SearchEndName(g.end)), "the policy has finished");
  EXPECT_LT(g.steps, 1000);
}

TEST(SearchSessionTest, TheEstimatesTakeTheBackgroundThePolicyLearns) {
  SearchSessionOptions o = At(kStart, 30);
  o.background_cps = 50.0;  // The true one is 25 cps.
  o.background_uncertainty = 0.5;
  auto learns = *SearchSession::Create(Area::Empty(10, 10), Make("bayes"), o);
  const Guidance g = Play(*learns, {kStart, {9.0, 9.0}, 0.0, 3}, 30);
  EXPECT_TRUE(learns->learns_background());
  EXPECT_LT(g.background_cps, 40.0);
  EXPECT_EQ(learns->background_cps(), g.background_cps);

  auto told = *SearchSession::Create(Area::Empty(10, 10), Make("gradient"), At(kStart, 5));
  const Guidance t = Play(*told, {kStart, {9.0, 9.0}, 0.0, 3}, 5);
  EXPECT_FALSE(told->learns_background());
  EXPECT_EQ(t.background_cps, 25.0);
}

TEST(SearchSessionTest, FinalEstimateIsTheRunningOneOrTheRefinedFit) {
  auto s = *SearchSession::Create(Area::Empty(10, 10), Make("bayes"), At(kStart));
  bool refined = true;
  EXPECT_FALSE(s->FinalEstimate(true, &refined).has_value());
  EXPECT_FALSE(refined);
  const Guidance g = Play(*s, {kStart, kSource, 1000.0, 3});
  const std::optional<SourceEstimate> running = s->FinalEstimate(false, &refined);
  ASSERT_TRUE(running.has_value());
  EXPECT_FALSE(refined);
  EXPECT_EQ(running->position.x, g.estimate.position.x);
  const std::optional<SourceEstimate> fit = s->FinalEstimate(true, &refined);
  ASSERT_TRUE(fit.has_value());
  EXPECT_TRUE(refined);
  EXPECT_NEAR(fit->position.x, kSource.x, 0.5);
  EXPECT_NEAR(fit->position.y, kSource.y, 0.5);
}

TEST(SearchSessionTest, ABorrowedPolicyServesOneSearchAfterAnother) {
  std::unique_ptr<Policy> shared = Make("bayes");
  std::vector<Cell> first, second;
  for (std::vector<Cell>* path : {&first, &second}) {
    auto s = *SearchSession::Create(Area::Empty(10, 10), shared.get(), At(kStart));
    Play(*s, {kStart, kSource, 1000.0, 3});
    for (const Measurement& m : s->state().history()) path->push_back(m.position);
  }
  EXPECT_EQ(first, second);
  EXPECT_TRUE(absl::IsInvalidArgument(
      SearchSession::Create(Area::Empty(10, 10), static_cast<Policy*>(nullptr), At(kStart))
          .status()));
}

TEST(SearchSessionTest, ASharedGridGivesTheSameSearchAsItsOwn) {
  const Area area = *Area::FromLayoutText(
      "..........\n..........\n..........\n...####...\n..........\n"
      "..........\n..........\n..........\n..........\n..........\n");
  SearchSessionOptions o = At(kStart);
  auto own = *SearchSession::Create(area, Make("bayes"), o);
  o.grid = std::make_shared<const CandidateGrid>(area);
  auto shared = *SearchSession::Create(area, Make("bayes"), o);
  const Guidance a = Play(*own, {kStart, kSource, 800.0, 5});
  const Guidance b = Play(*shared, {kStart, kSource, 800.0, 5});
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.end, b.end);
  EXPECT_EQ(a.source_probability, b.source_probability);
}

// A bayes search on 64 x 64 that never finds a source (every count is the background): its
// policy's memory is flat once its caches are full, and the whole search stays within its
// stated most, at most 32 MiB.
TEST(SearchSessionTest, ABayesSearchOn64x64StaysWithinItsBoundAndItsPolicyFlat) {
  const Area area = Area::Empty(64, 64);
  absl::StatusOr<std::unique_ptr<SearchSession>> s =
      SearchSession::Create(area, Make("bayes"), At(kStart, 600));
  ASSERT_TRUE(s.ok()) << s.status();
  const std::int64_t most = (*s)->MostMemoryBytes();
  EXPECT_LE(most, 32 << 20);
  Measurement m{kStart, 25.0, 1.0};
  std::int64_t policy_at_400 = 0;
  for (int step = 1; step <= 500; ++step) {
    absl::StatusOr<Guidance> g = (*s)->Observe(m);
    ASSERT_TRUE(g.ok()) << g.status();
    ASSERT_TRUE(g->next_move) << "ended after " << step;
    m = {Neighbor(m.position, *g->next_move), 25.0, 1.0};
    if (step == 400) policy_at_400 = (*s)->policy().MemoryBytes();
  }
  // Its caches (the tour's paths from and to many nodes among them) are full by move 400.
  EXPECT_GT(policy_at_400, 4 << 20);
  EXPECT_EQ((*s)->policy().MemoryBytes(), policy_at_400);
  EXPECT_LE((*s)->MemoryBytes(), most);
}

// A search rebuilt by replaying its first measurements goes on with the moves of the search
// that took them all: on an open area, and on a building floor where bayes walks its tour.
TEST(SearchSessionTest, AReplayedSearchGoesOnAsTheOriginal) {
  SiteOptions floor;
  floor.family = SiteFamily::kBuildingFloor;
  floor.width = 20;
  floor.height = 20;
  floor.seed = 3;
  const Area floor_area = *GenerateSite(floor);
  struct Case {
    std::string policy;
    Area area;
    Point source;
  };
  for (const Case& c :
       {Case{"bayes", Area::Empty(10, 10), kSource}, Case{"bayes", floor_area, {16.4, 17.2}},
        Case{"dqn", OneWallArea(), kSource}, Case{"gradient", Area::Empty(10, 10), kSource},
        Case{"uniform1", Area::Empty(10, 10), kSource}}) {
    const int max_steps = 160;
    auto original = *SearchSession::Create(c.area, Make(c.policy), At(kStart, max_steps));
    SearchEnvOptions eo;
    eo.end_at_source = false;
    eo.max_steps = max_steps;
    SearchEnv env(eo);
    ASSERT_TRUE(env.Reset(c.area, {kStart, c.source, 400.0, 11}).ok());
    std::vector<Measurement> taken = {env.first_measurement()};
    std::vector<Move> moves;
    absl::StatusOr<Guidance> g = original->Observe(taken.back());
    int touring = 0;  // Moves of bayes's tour.
    while (g.ok() && g->next_move) {
      const auto* bayes = dynamic_cast<const BayesPolicy*>(&original->policy());
      touring += bayes != nullptr && bayes->tour_target() ? 1 : 0;
      moves.push_back(*g->next_move);
      taken.push_back(env.Step(*g->next_move).measurement);
      g = original->Observe(taken.back());
    }
    ASSERT_GE(moves.size(), 8u) << c.policy;
    if (c.area.Hash() == floor_area.Hash()) {
      EXPECT_GT(touring, 0) << "the tour was not walked";
    }
    for (const size_t replayed : {size_t{1}, moves.size() / 2, moves.size() - 1}) {
      auto rebuilt = *SearchSession::Create(c.area, Make(c.policy), At(kStart, max_steps));
      for (size_t i = 0; i < replayed; ++i) {
        absl::StatusOr<Guidance> r = rebuilt->Replay(taken[i]);
        ASSERT_TRUE(r.ok()) << r.status();
        EXPECT_FALSE(r->next_move.has_value());
      }
      for (size_t i = replayed; i < taken.size(); ++i) {
        absl::StatusOr<Guidance> r = rebuilt->Observe(taken[i]);
        ASSERT_TRUE(r.ok()) << r.status();
        if (i < moves.size()) {
          ASSERT_EQ(r->next_move, moves[i])
              << c.policy << " on " << c.area.width() << "x" << c.area.height() << ", replayed "
              << replayed << ", measurement " << i;
        }
      }
      EXPECT_EQ(rebuilt->end(), original->end());
    }
  }
}

// A policy that shares its posterior (the one a detector-window dqn model keeps) and walks
// toward its most likely node, for the session's side of the sharing.
class PosteriorWalker final : public Policy {
 public:
  std::string name() const override { return "walker"; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override {
    posterior_.emplace(area, DqnPolicy::WindowPosterior(setup.background_cps, 0.0));
    observed_ = 0;
    return absl::OkStatus();
  }
  std::optional<Move> NextMove(const SearchState& state) override {
    const std::vector<double>& mass = SharedPosterior(state)->NodeMass();
    const Cell target = state.area().CellAt(
        static_cast<int>(std::max_element(mass.begin(), mass.end()) - mass.begin()));
    const Cell here = state.position();
    if (target.x != here.x) return target.x > here.x ? Move::kRight : Move::kLeft;
    return target.y > here.y ? Move::kUp : Move::kDown;
  }
  bool SharesPosterior() const override { return true; }
  const SourcePosterior* SharedPosterior(const SearchState& state) override {
    for (; observed_ < state.history().size(); ++observed_) {
      posterior_->Observe(state.history()[observed_]);
    }
    return &*posterior_;
  }
  std::int64_t MemoryBytes() const override { return posterior_->MemoryBytes(); }

 private:
  std::optional<SourcePosterior> posterior_;
  size_t observed_ = 0;
};

TEST(SearchSessionTest, APolicysSharedPosteriorGivesTheEstimateAndTheStop) {
  auto walker = std::make_unique<PosteriorWalker>();
  PosteriorWalker* w = walker.get();
  auto s = *SearchSession::Create(Area::Empty(10, 10), std::move(walker), At(kStart));
  const Guidance g = Play(*s, {kStart, kSource, 1000.0, 3});
  EXPECT_EQ(g.end, SearchEnd::kSourceReached);
  EXPECT_EQ(s->state().position(), NearestNode(kSource));
  ASSERT_TRUE(g.estimate.has_signal);
  EXPECT_NEAR(g.estimate.position.x, kSource.x, 0.75);
  EXPECT_NEAR(g.estimate.position.y, kSource.y, 0.75);
  // One position per node: the probability near the detector is the mass of its node and
  // its four neighbours.
  const SourcePosterior& post = *w->SharedPosterior(s->state());
  const Area area = Area::Empty(10, 10);
  const Cell here = NearestNode(kSource);
  double near = 0.0;
  for (const Cell c : {here, Cell{here.x + 1, here.y}, Cell{here.x - 1, here.y},
                       Cell{here.x, here.y + 1}, Cell{here.x, here.y - 1}}) {
    near += post.NodeMass()[static_cast<size_t>(area.Index(c))];
  }
  EXPECT_NEAR(g.source_probability, near, 1e-9);
  // The sigmas never claim more than a node-sized grid can tell.
  EXPECT_GE(g.estimate.sigma_x, 1.0 / std::sqrt(12.0) - 1e-12);
  // No candidate grid of its own: the session holds the state and the one posterior.
  EXPECT_LE(s->MemoryBytes(), 64 << 10);
  EXPECT_LE(s->MemoryBytes() - w->MemoryBytes(), 16 << 10);
}

TEST(SearchSessionTest, ASharedPosteriorFarFromTheSourceDoesNotStop) {
  auto s = *SearchSession::Create(Area::Empty(10, 10), std::make_unique<PosteriorWalker>(),
                                  At(kStart, 3));
  const Guidance g = Play(*s, {kStart, {9.1, 9.2}, 300.0, 3}, 3);
  EXPECT_EQ(g.end, SearchEnd::kStepLimit);
  EXPECT_LT(g.source_probability, 0.5);
}

}  // namespace
}  // namespace radsearch
