#include "server/planner/session_manager.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "absl/strings/str_format.h"
#include "models/policy/policy_registry.h"
#include "models/sim/radiation_field.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"
#include "models/store/model_store.h"
#include "server/planner/session_store.h"
#include "tests/support/redis_server.h"
#include "tests/support/test_store.h"

namespace radsearch::planner {
namespace {

// The identity that starts the tests' sessions.
const std::string kRover = "rover-7";

class SessionManagerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_dir_ = testing::ShippedStoreCopy(dir_.str() + "/store");
    testing::ShippedStoreCopy(dir_.str() + "/store", kPaperModelName);
    ModelRegistry::Options ro;
    ro.store_dir = store_dir_;
    ro.poll_seconds = 0;
    registry_ = *ModelRegistry::Create(ro);
  }
  std::unique_ptr<SessionManager> Make(SessionManager::Options o = {}) {
    o.sweep_seconds = 0;
    o.clock = [this] { return now_; };
    return std::make_unique<SessionManager>(o, registry_.get());
  }
  static StartParams Params(const std::string& policy = "") {
    StartParams p;
    p.owner = kRover;
    p.area = OneWallArea();
    p.policy = policy;
    return p;
  }
  testing::ScratchDir dir_;
  std::string store_dir_;
  std::unique_ptr<ModelRegistry> registry_;
  Clock::time_point now_ = Clock::time_point() + std::chrono::hours(1);
};

TEST_F(SessionManagerTest, StartPinsTheDefaultModel) {
  auto m = Make();
  absl::StatusOr<StartResult> r = m->StartSearch(Params());
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->policy, "dqn");
  EXPECT_EQ(r->model, kDefaultModelName);
  EXPECT_EQ(r->model_version, 1);
  EXPECT_EQ(r->session_id.size(), 32u);
  EXPECT_EQ(m->live_sessions(), 1);
  absl::StatusOr<StartResult> g = m->StartSearch(Params("gradient"));
  ASSERT_TRUE(g.ok());
  EXPECT_TRUE(g->model.empty());
  EXPECT_NE(g->session_id, r->session_id);
}

TEST_F(SessionManagerTest, ASessionAnswersOnlyTheIdentityThatStartedIt) {
  auto m = Make();
  absl::StatusOr<StartResult> r = m->StartSearch(Params("gradient"));
  ASSERT_TRUE(r.ok()) << r.status();
  const Measurement first{{0, 0}, 30.0, 1.0};
  const absl::Status hijack = m->Observe(r->session_id, "mallory", first).status();
  EXPECT_TRUE(absl::IsNotFound(hijack)) << hijack;
  EXPECT_EQ(hijack.message(), "no live session '" + r->session_id + "'");
  EXPECT_TRUE(absl::IsNotFound(m->EndSearch(r->session_id, "mallory").status()));
  EXPECT_EQ(m->live_sessions(), 1);
  EXPECT_TRUE(m->Observe(r->session_id, kRover, first).ok());
  EXPECT_TRUE(m->EndSearch(r->session_id, kRover).ok());
}

TEST_F(SessionManagerTest, TheMemoryOfEndedLargeSessionsGoesBackAtTheNextSweep) {
  auto m = Make();
  absl::StatusOr<StartResult> r = m->StartSearch(Params("bayes"));
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(m->Observe(r->session_id, kRover, {{0, 0}, 30.0, 1.0}).ok());
  m->SweepIdle();
  EXPECT_EQ(m->memory_trims(), 0);  // Nothing ended yet.
  ASSERT_TRUE(m->EndSearch(r->session_id, kRover).ok());
  m->SweepIdle();
  EXPECT_EQ(m->memory_trims(), 1);
  m->SweepIdle();
  EXPECT_EQ(m->memory_trims(), 1);
  // A small session's end asks for nothing.
  r = m->StartSearch(Params("gradient"));
  ASSERT_TRUE(m->EndSearch(r->session_id, kRover).ok());
  m->SweepIdle();
  EXPECT_EQ(m->memory_trims(), 1);
}

TEST_F(SessionManagerTest, ASearchPastTheMemoryBudgetIsRefusedNamingTheNumbers) {
  StartParams big = Params("bayes");
  big.area = Area::Empty(64, 64);
  big.max_steps = 512;  // 8 x the side.
  std::int64_t one = 0;
  {
    auto probe = Make(SessionManager::Options{});
    ASSERT_TRUE(probe->StartSearch(big).ok());
    one = probe->reserved_bytes();
  }
  EXPECT_GT(one, 8 << 20);
  EXPECT_LE(one, 32 << 20);  // The bound that a bayes search on 64 x 64 keeps within.
  SessionManager::Options o;
  o.max_session_memory_bytes = one * 3 / 2;  // One fits, two do not.
  auto m = Make(o);
  absl::StatusOr<StartResult> first = m->StartSearch(big);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(m->reserved_bytes(), one);
  const absl::Status second = m->StartSearch(big).status();
  EXPECT_TRUE(absl::IsResourceExhausted(second)) << second;
  const double mib = one / 1048576.0;
  EXPECT_NE(second.message().find(absl::StrFormat(
                "this 'bayes' search would hold up to an estimated %.1f MiB, and the planner's "
                "live sessions hold %.1f MiB of its %.1f MiB (--max-session-memory)",
                mib, mib, o.max_session_memory_bytes / 1048576.0)),
            std::string::npos)
      << second;
  // Small searches still fit, and the budget comes back when the big one ends.
  ASSERT_TRUE(m->StartSearch(Params("gradient")).ok());
  ASSERT_TRUE(m->EndSearch(first->session_id, kRover).ok());
  EXPECT_TRUE(m->StartSearch(big).ok());
}

struct BadStart {
  const char* name;
  std::function<void(StartParams&)> change;
  absl::StatusCode code;
  const char* says;  // The message names what was wrong with the value sent.
};

TEST_F(SessionManagerTest, BadStartsAreRefusedPrecisely) {
  const BadStart cases[] = {
      {"start on a wall",
       [](StartParams& p) {
         p.start = {5, 0};
       },
       absl::StatusCode::kInvalidArgument, "start (5, 0) is a wall"},
      {"start off the area",
       [](StartParams& p) {
         p.start = {-1, 0};
       },
       absl::StatusCode::kInvalidArgument, "start (-1, 0) lies off the 10 x 10 area"},
      {"denormal background", [](StartParams& p) { p.background_cps = 1e-310; },
       absl::StatusCode::kInvalidArgument,
       "background_cps must be in 0.001..1e+09 cps, got 1e-310 (0 = 25 cps)"},
      {"unknown policy", [](StartParams& p) { p.policy = "teleport"; }, absl::StatusCode::kNotFound,
       "unknown policy 'teleport'"},
      {"evaluation-only policy", [](StartParams& p) { p.policy = "oracle"; },
       absl::StatusCode::kInvalidArgument, "evaluation only"},
      {"unknown model", [](StartParams& p) { p.model = "nope"; }, absl::StatusCode::kNotFound,
       "no model 'nope'"},
      {"unknown version", [](StartParams& p) { p.model_version = 9; }, absl::StatusCode::kNotFound,
       "no version 9"},
      {"negative version", [](StartParams& p) { p.model_version = -1; },
       absl::StatusCode::kInvalidArgument, "model_version must be >= 0 (0 = the newest), got -1"},
      {"model for a policy without",
       [](StartParams& p) {
         p.policy = "gradient";
         p.model = kDefaultModelName;
       },
       absl::StatusCode::kInvalidArgument, "uses no model"},
      {"negative background", [](StartParams& p) { p.background_cps = -3; },
       absl::StatusCode::kInvalidArgument, "got -3"},
      {"NaN background", [](StartParams& p) { p.background_cps = std::nan(""); },
       absl::StatusCode::kInvalidArgument, "got nan"},
      {"huge max_steps", [](StartParams& p) { p.max_steps = 1 << 30; },
       absl::StatusCode::kInvalidArgument, "got 1073741824"},
      {"negative max_steps", [](StartParams& p) { p.max_steps = -5; },
       absl::StatusCode::kInvalidArgument, "max_steps must be in 1..100000 (0 = 100), got -5"},
      {"area too large for the paper's model",
       [](StartParams& p) {
         p.area = Area::Empty(20, 20);
         p.model = kPaperModelName;
       },
       absl::StatusCode::kInvalidArgument, "area is 20 x 20 nodes"},
  };
  auto m = Make();
  for (const BadStart& c : cases) {
    StartParams p = Params();
    c.change(p);
    absl::StatusOr<StartResult> r = m->StartSearch(p);
    EXPECT_EQ(r.status().code(), c.code) << c.name << ": " << r.status();
    EXPECT_NE(r.status().message().find(c.says), std::string::npos) << c.name << ": " << r.status();
  }
  EXPECT_EQ(m->live_sessions(), 0);
}

TEST_F(SessionManagerTest, BadMeasurementsChangeNothing) {
  auto m = Make();
  const std::string id = m->StartSearch(Params())->session_id;
  const double inf = std::numeric_limits<double>::infinity();
  const Measurement bad_first[] = {{{1, 0}, 30, 1},   {{0, 0}, -1, 1},  {{0, 0}, std::nan(""), 1},
                                   {{0, 0}, inf, 1},  {{0, 0}, 30, 0},  {{0, 0}, 30, -1},
                                   {{0, 0}, 1e12, 1}, {{0, 0}, 30, 1e6}};
  for (const Measurement& b : bad_first) {
    EXPECT_TRUE(absl::IsInvalidArgument(m->Observe(id, kRover, b).status()))
        << b.position.x << "," << b.position.y << " " << b.counts << " " << b.dwell_seconds;
  }
  absl::StatusOr<GuidanceResult> g = m->Observe(id, kRover, {{0, 0}, 30, 1});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->steps, 0);
  ASSERT_TRUE(g->next_move.has_value());
  // Two nodes away, a wall, off the area: refused; the search goes on from (0, 0).
  for (const Cell c : {Cell{2, 0}, Cell{1, 1}, Cell{0, -1}}) {
    EXPECT_TRUE(absl::IsInvalidArgument(m->Observe(id, kRover, {c, 30, 1}).status()));
  }
  g = m->Observe(id, kRover, {{0, 0}, 30, 1});  // A failed move: the same node again.
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->steps, 1);
  EXPECT_TRUE(absl::IsNotFound(m->Observe("no-such-session", kRover, {{0, 0}, 30, 1}).status()));
}

TEST_F(SessionManagerTest, EndedSearchesRefuseMoreMeasurements) {
  auto m = Make();
  StartParams p = Params();
  p.max_steps = 2;
  const std::string id = m->StartSearch(p)->session_id;
  Cell at{0, 0};
  absl::StatusOr<GuidanceResult> g;
  for (int i = 0; i < 3; ++i) {
    g = m->Observe(id, kRover, {at, 26, 1});
    ASSERT_TRUE(g.ok()) << g.status();
    if (g->next_move) {
      const Cell n = Neighbor(at, *g->next_move);
      if (p.area.IsFree(n)) at = n;
    }
  }
  EXPECT_TRUE(g->ended());
  EXPECT_FALSE(g->next_move.has_value());
  EXPECT_EQ(g->steps, 2);
  const absl::Status after_end = m->Observe(id, kRover, {at, 26, 1}).status();
  EXPECT_TRUE(absl::IsFailedPrecondition(after_end));
  EXPECT_NE(after_end.message().find("has ended after"), std::string::npos) << after_end;
  EXPECT_NE(after_end.message().find("; call EndSearch"), std::string::npos) << after_end;
  absl::StatusOr<EndResult> e = m->EndSearch(id, kRover, /*refine=*/true);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->steps, 2);
  EXPECT_TRUE(e->refined);
  EXPECT_TRUE(absl::IsNotFound(m->EndSearch(id, kRover).status()));
  EXPECT_EQ(m->live_sessions(), 0);
}

TEST_F(SessionManagerTest, FindsTheSourceAndSaysSo) {
  auto m = Make();
  const Area area = OneWallArea();
  const EpisodeSpec spec{{0, 0}, {8.2, 2.3}, 1000.0, 3};
  SearchEnvOptions eo;
  eo.end_at_source = false;
  SearchEnv env(eo);
  ASSERT_TRUE(env.Reset(area, spec).ok());
  const std::string id = m->StartSearch(Params())->session_id;
  absl::StatusOr<GuidanceResult> g = m->Observe(id, kRover, env.first_measurement());
  while (g.ok() && !g->ended()) g = m->Observe(id, kRover, env.Step(*g->next_move).measurement);
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_TRUE(g->source_reached);
  EXPECT_EQ(env.position(), env.source_node());
  EXPECT_GE(g->source_probability, 0.95);
  EXPECT_TRUE(g->estimate.has_signal);
  EXPECT_NEAR(g->estimate.position.x, 8.2, 0.6);
  EXPECT_NEAR(g->estimate.position.y, 2.3, 0.6);
  absl::StatusOr<EndResult> e = m->EndSearch(id, kRover, true);
  ASSERT_TRUE(e.ok());
  // One search's refined estimate: near the truth, not exact (this path ends along one
  // row, which leaves a ridge in the likelihood between distance and intensity).
  EXPECT_NEAR(e->final_estimate->position.x, 8.2, 0.3);
  EXPECT_NEAR(e->final_estimate->position.y, 2.3, 0.3);
  EXPECT_NEAR(e->final_estimate->intensity_cps, 1000, 300);
}

TEST_F(SessionManagerTest, AMirrorImageAcrossThePathShowsInTheSigma) {
  // Straight up column x = 1 of the empty area to a source at (1.4, 8.2): the counts cannot
  // tell it from its mirror image at (0.6, 8.2). Both lie in node (1, 8)'s square, so the
  // search is over there, but the refined estimate must not claim to know the side.
  auto m = Make();
  StartParams p = Params("uniform1");  // Its moves are not followed; the path is fixed.
  p.area = Area::Empty(10, 10);
  p.start = {1, 0};
  const std::string id = m->StartSearch(p)->session_id;
  const Point source{1.4, 8.2};
  absl::StatusOr<GuidanceResult> g;
  for (int y = 0; y <= 8; ++y) {
    const Cell at{1, y};
    g = m->Observe(id, kRover, {at, 25 + 1000 * InverseSquareGain(p.area, at, source), 1});
    ASSERT_TRUE(g.ok()) << g.status();
    if (g->ended()) break;
  }
  EXPECT_TRUE(g->source_reached);
  EXPECT_EQ(g->steps, 8);
  absl::StatusOr<EndResult> e = m->EndSearch(id, kRover, true);
  ASSERT_TRUE(e.ok());
  ASSERT_TRUE(e->refined);
  EXPECT_NEAR(e->final_estimate->position.y, 8.2, 0.2);
  EXPECT_NEAR(std::abs(e->final_estimate->position.x - 1.0), 0.4, 0.2);
  EXPECT_GT(e->final_estimate->sigma_x, 0.3);
}

// Plays session `id` of `m` against `env` (reset) to its end, checking that every move is
// `right`'s; returns the number of moves `wrong` would have made otherwise, -1 on a failure.
int MovesOffTheWrongPolicy(SessionManager* m, const std::string& id, SearchEnv& env, Policy& right,
                           Policy& wrong) {
  SearchState state(env.area());
  int differ = 0;
  absl::StatusOr<GuidanceResult> g = m->Observe(id, kRover, env.first_measurement());
  if (!state.Observe(env.first_measurement()).ok()) return -1;
  while (g.ok() && !g->ended()) {
    if (!g->next_move.has_value()) return -1;
    EXPECT_EQ(*g->next_move, *right.NextMove(state));
    differ += *g->next_move != *wrong.NextMove(state) ? 1 : 0;
    const Measurement next = env.Step(*g->next_move).measurement;
    if (!state.Observe(next).ok()) return -1;
    g = m->Observe(id, kRover, next);
  }
  EXPECT_TRUE(g.ok()) << g.status();
  EXPECT_TRUE(g.ok() && g->source_reached);
  return differ;
}

// Starts a session with `p` and plays it, with MovesOffTheWrongPolicy, against a 1000 cps
// source at `source` over a true background of `background_cps`.
int MovesOffTheWrongPolicyFor(SessionManager* m, const StartParams& p, Point source,
                              double background_cps, Policy& right, Policy& wrong) {
  absl::StatusOr<StartResult> started = m->StartSearch(p);
  EXPECT_TRUE(started.ok()) << started.status();
  SearchEnvOptions eo;
  eo.background_cps = background_cps;
  eo.end_at_source = false;
  SearchEnv env(eo);
  if (!started.ok() || !env.Reset(p.area, {p.start, source, 1000.0, 4}).ok()) return -1;
  return MovesOffTheWrongPolicy(m, started->session_id, env, right, wrong);
}

std::unique_ptr<Policy> ResetBayes(const Area& area, const PolicyOptions& o,
                                   double background_cps = 25.0,
                                   double background_uncertainty = 0.0) {
  absl::StatusOr<std::unique_ptr<Policy>> policy = PolicyRegistry::Global().Create("bayes", o);
  EXPECT_TRUE(policy.ok()) << policy.status();
  SearchSetup setup;
  setup.background_cps = background_cps;
  setup.background_uncertainty = background_uncertainty;
  EXPECT_TRUE((*policy)->Reset(area, setup).ok());
  return *std::move(policy);
}

TEST_F(SessionManagerTest, BayesSessionsModelTheSearchsBackground) {
  // Over a 100 cps background the planner's bayes moves are those of a bayes policy told
  // 100 cps, and not those of one that assumes the default 25 cps.
  auto m = Make();
  StartParams p = Params("bayes");
  p.background_cps = 100.0;
  auto right = ResetBayes(p.area, {}, 100.0);
  auto wrong = ResetBayes(p.area, {}, 25.0);
  EXPECT_GT(MovesOffTheWrongPolicyFor(m.get(), p, {6.3, 7.6}, 100.0, *right, *wrong), 0);
}

// The background the last of 12 answers took (Guidance.background_cps) in a session `p` that
// measures 25 cps wherever it goes.
double BackgroundAfterFlatCounts(SessionManager* m, const StartParams& p) {
  absl::StatusOr<StartResult> started = m->StartSearch(p);
  EXPECT_TRUE(started.ok()) << started.status();
  if (!started.ok()) return 0.0;
  Cell at = p.start;
  absl::StatusOr<GuidanceResult> g;
  for (int i = 0; i < 12; ++i) {
    g = m->Observe(started->session_id, kRover, {at, 25, 1.0});
    EXPECT_TRUE(g.ok() && g->next_move) << g.status();
    if (!g.ok() || !g->next_move) return 0.0;
    at = Neighbor(at, *g->next_move);
  }
  EXPECT_TRUE(m->EndSearch(started->session_id, kRover, false).ok());
  return g->background_cps;
}

TEST_F(SessionManagerTest, BayesSessionsLearnAnUncertainBackground) {
  // Told 18 cps to within about 20 % over a true 25 cps, the planner's bayes moves are those
  // of a bayes policy told so, and not those of one that takes 18 cps as known.
  auto m = Make();
  StartParams p = Params("bayes");
  p.background_cps = 18.0;
  p.background_uncertainty = 0.2;
  auto right = ResetBayes(p.area, {}, 18.0, 0.2);
  auto wrong = ResetBayes(p.area, {}, 18.0, 0.0);
  EXPECT_GT(MovesOffTheWrongPolicyFor(m.get(), p, {8.3, 2.2}, 25.0, *right, *wrong), 0);

  // Its answers, and the estimates in them, take the background it learns: 25 counts a second
  // wherever it goes. Told as known, the background stays the told one.
  EXPECT_NEAR(BackgroundAfterFlatCounts(m.get(), p), 25.0, 2.5);
  p.background_uncertainty = 0.0;
  EXPECT_EQ(BackgroundAfterFlatCounts(m.get(), p), 18.0);

  // An uncertainty for a policy that takes the background as known, or out of 0..1, is
  // refused.
  StartParams gradient = Params("gradient");
  gradient.background_uncertainty = 0.2;
  absl::Status s = m->StartSearch(gradient).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("takes the background as known"), std::string::npos) << s.message();
  for (double bad : {-0.1, 1.5, std::nan("")}) {
    p.background_uncertainty = bad;
    s = m->StartSearch(p).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(s.message().find("background_uncertainty must be in 0..1"), std::string::npos)
        << s.message();
  }
}

TEST_F(SessionManagerTest, DqnSessionsWithTheSourcePlaneLearnAnUncertainBackground) {
  // The shipped model reads the source plane, whose posterior learns the background as
  // bayes's does; a model without it takes the background as known, and says so.
  auto m = Make();
  StartParams p = Params("dqn");
  p.background_cps = 18.0;
  p.background_uncertainty = 0.2;
  EXPECT_NEAR(BackgroundAfterFlatCounts(m.get(), p), 25.0, 3.0);
  p.background_uncertainty = 0.0;
  EXPECT_EQ(BackgroundAfterFlatCounts(m.get(), p), 18.0);
  nn::NetworkSpec spec;
  spec.input_channels = SearchState::kNumPlanes;
  nn::QNetwork net = *nn::QNetwork::Create(spec);
  net.Init(1);
  ASSERT_TRUE(ModelStore(store_dir_).Publish("three-planes", net, nlohmann::json::object()).ok());
  registry_->Refresh();
  p.model = "three-planes";
  p.background_uncertainty = 0.2;
  const absl::Status s = m->StartSearch(p).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("takes the background as known"), std::string::npos) << s.message();
}

TEST_F(SessionManagerTest, BayesSessionsTakeAnIntensityRange) {
  // A session told that the source is 800-1250 cps moves as a bayes policy told so, and not
  // as one with the default range.
  auto m = Make();
  StartParams p = Params("bayes");
  p.min_intensity_cps = 800.0;
  p.max_intensity_cps = 1250.0;
  PolicyOptions told;
  told.min_intensity_cps = 800.0;
  told.max_intensity_cps = 1250.0;
  auto right = ResetBayes(p.area, told);
  auto wrong = ResetBayes(p.area, {});
  EXPECT_GT(MovesOffTheWrongPolicyFor(m.get(), p, {6.3, 7.6}, 25.0, *right, *wrong), 0);

  // A range for a policy that has none, or one that is empty, is refused.
  StartParams dqn = Params("dqn");
  dqn.max_intensity_cps = 1250.0;
  absl::Status s = m->StartSearch(dqn).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("intensity range"), std::string::npos) << s.message();
  p.min_intensity_cps = 2000.0;
  s = m->StartSearch(p).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("0 < min < max"), std::string::npos) << s.message();
}

TEST_F(SessionManagerTest, AToldIntensityRangeBoundsTheEstimates) {
  // Two spots leave a 500 cps source at (1.2, 0.9) anywhere on a circle, each point with its
  // own strength; told 450-550 cps, the running and the refined estimate find the point.
  auto m = Make();
  StartParams p = Params("bayes");
  p.area = Area::Empty(10, 10);
  p.min_intensity_cps = 450.0;
  p.max_intensity_cps = 550.0;
  const std::string id = m->StartSearch(p)->session_id;
  const Point source{1.2, 0.9};
  absl::StatusOr<GuidanceResult> g;
  for (Cell c : {Cell{0, 0}, Cell{1, 0}}) {
    g = m->Observe(id, kRover, {c, 25.0 + 500.0 * InverseSquareGain(p.area, c, source), 1.0});
    ASSERT_TRUE(g.ok()) << g.status();
  }
  for (const SourceEstimate& e :
       {g->estimate, *m->EndSearch(id, kRover, /*refine=*/true)->final_estimate}) {
    EXPECT_TRUE(e.has_signal);
    EXPECT_GE(e.intensity_cps, 450.0);
    EXPECT_LE(e.intensity_cps, 550.0);
    EXPECT_NEAR(e.position.x, source.x, 0.25);
    EXPECT_NEAR(e.position.y, source.y, 0.25);
  }
}

TEST_F(SessionManagerTest, AFixedScanEndsWhenItsPatternEnds) {
  auto m = Make();
  StartParams p = Params("uniform1");
  p.area = Area::Empty(10, 10);
  const std::string id = m->StartSearch(p)->session_id;
  Cell at{0, 0};
  int steps = 0;
  absl::StatusOr<GuidanceResult> g = m->Observe(id, kRover, {at, 25, 1});
  while (g.ok() && !g->ended()) {
    const Cell n = Neighbor(at, *g->next_move);
    if (p.area.IsFree(n)) at = n;
    g = m->Observe(id, kRover, {at, 25, 1});
    ++steps;
  }
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(steps, 28);
  EXPECT_FALSE(g->source_reached);
}

TEST_F(SessionManagerTest, CapOnLiveSessions) {
  SessionManager::Options o;
  o.max_sessions = 3;
  auto m = Make(o);
  std::vector<std::string> ids;
  ids.reserve(3);
  for (int i = 0; i < 3; ++i) ids.push_back(m->StartSearch(Params())->session_id);
  EXPECT_TRUE(absl::IsResourceExhausted(m->StartSearch(Params()).status()));
  ASSERT_TRUE(m->EndSearch(ids[0], kRover).ok());
  EXPECT_TRUE(m->StartSearch(Params()).ok());
}

TEST_F(SessionManagerTest, LargeStateSessionsHaveTheirOwnCap) {
  SessionManager::Options o;
  o.max_large_sessions = 2;
  o.idle_timeout_seconds = 60;
  auto m = Make(o);
  const std::string first = m->StartSearch(Params("bayes"))->session_id;
  ASSERT_TRUE(m->StartSearch(Params("bayes")).ok());
  const absl::Status full = m->StartSearch(Params("bayes")).status();
  EXPECT_TRUE(absl::IsResourceExhausted(full)) << full;
  EXPECT_NE(full.message().find("bayes"), std::string::npos);
  EXPECT_TRUE(m->StartSearch(Params("gradient")).ok());  // Other policies are not held back.
  ASSERT_TRUE(m->EndSearch(first, kRover).ok());
  EXPECT_TRUE(m->StartSearch(Params("bayes")).ok());
  now_ += std::chrono::seconds(120);
  EXPECT_EQ(m->SweepIdle(), 3);
  EXPECT_TRUE(m->StartSearch(Params("bayes")).ok());
  EXPECT_TRUE(m->StartSearch(Params("bayes")).ok());
}

TEST_F(SessionManagerTest, DqnSessionsWithTheSourcePlaneCountAsLarge) {
  // Two models beside the shipped one: the paper's three planes, and five (the policy then
  // keeps the source plane's posterior for its search).
  const ModelStore store(store_dir_);
  for (const auto& [name, planes] : {std::pair<const char*, int>{"three-planes", 3},
                                     std::pair<const char*, int>{"five-planes", 5}}) {
    nn::NetworkSpec spec;
    spec.input_channels = planes;
    nn::QNetwork net = *nn::QNetwork::Create(spec);
    net.Init(1);
    ASSERT_TRUE(store.Publish(name, net, nlohmann::json::object()).ok());
  }
  registry_->Refresh();
  SessionManager::Options o;
  o.max_large_sessions = 1;
  auto m = Make(o);
  StartParams five = Params("dqn");
  five.model = "five-planes";
  StartParams three = Params("dqn");
  three.model = "three-planes";
  const std::string first = m->StartSearch(five)->session_id;
  const absl::Status full = m->StartSearch(five).status();
  EXPECT_TRUE(absl::IsResourceExhausted(full)) << full;
  EXPECT_TRUE(absl::IsResourceExhausted(m->StartSearch(Params("bayes")).status()));
  EXPECT_TRUE(m->StartSearch(three).ok());
  ASSERT_TRUE(m->EndSearch(first, kRover).ok());
  EXPECT_TRUE(m->StartSearch(five).ok());
}

TEST_F(SessionManagerTest, IdleSessionsAreFreed) {
  SessionManager::Options o;
  o.idle_timeout_seconds = 60;
  auto m = Make(o);
  const std::string old_id = m->StartSearch(Params())->session_id;
  now_ += std::chrono::seconds(50);
  const std::string fresh = m->StartSearch(Params())->session_id;
  EXPECT_EQ(m->SweepIdle(), 0);
  now_ += std::chrono::seconds(20);
  ASSERT_TRUE(m->Observe(fresh, kRover, {{0, 0}, 30, 1}).ok());  // Touching keeps it.
  EXPECT_EQ(m->SweepIdle(), 1);
  EXPECT_TRUE(absl::IsNotFound(m->Observe(old_id, kRover, {{0, 0}, 30, 1}).status()));
  EXPECT_TRUE(m->Observe(fresh, kRover, {{0, 0}, 30, 1}).ok());
  EXPECT_EQ(m->live_sessions(), 1);
}

TEST_F(SessionManagerTest, ASessionKeepsItsVersionWhenANewOneIsPublished) {
  auto m = Make();
  const std::string old_id = m->StartSearch(Params())->session_id;
  ASSERT_TRUE(ModelStore(store_dir_).Publish(kDefaultModelName, *LoadDefaultModel(), {}).ok());
  registry_->Refresh();
  absl::StatusOr<StartResult> fresh = m->StartSearch(Params());
  EXPECT_EQ(fresh->model_version, 2);
  // The old session still answers with the version it pinned (its model stays loaded).
  EXPECT_TRUE(m->Observe(old_id, kRover, {{0, 0}, 30, 1}).ok());
}

// Planner replicas sharing their searches through one real Redis (SessionStore).
class SharedSessionsTest : public SessionManagerTest {
 protected:
  void SetUp() override {
    SessionManagerTest::SetUp();
    ASSERT_TRUE(redis_.ready());
    client_ = redis_.Client();
    ASSERT_NE(client_, nullptr);
    store_ = std::make_unique<SessionStore>(client_.get(), SessionStore::Options());
  }
  // A replica: its own sessions, the shared store.
  std::unique_ptr<SessionManager> Replica() {
    SessionManager::Options o;
    o.store = store_.get();
    return Make(o);
  }
  // Plays `spec` to its end, each Observe on the replica `pick(i)` chooses for measurement i;
  // returns the moves.
  static std::vector<Move> Play(const std::function<SessionManager*(int)>& pick,
                                const std::string& policy, std::uint64_t seed) {
    const EpisodeSpec spec{{0, 0}, {7.4, 6.1}, 1000.0, seed};
    SearchEnvOptions eo;
    eo.end_at_source = false;
    SearchEnv env(eo);
    EXPECT_TRUE(env.Reset(OneWallArea(), spec).ok());
    StartParams p = Params(policy);
    p.seed = seed;
    absl::StatusOr<StartResult> started = pick(0)->StartSearch(p);
    EXPECT_TRUE(started.ok()) << started.status();
    std::vector<Move> moves;
    Measurement m = env.first_measurement();
    for (int i = 1;; ++i) {
      absl::StatusOr<GuidanceResult> g = pick(i)->Observe(started->session_id, kRover, m, i);
      EXPECT_TRUE(g.ok()) << g.status();
      if (!g.ok() || g->ended()) break;
      moves.push_back(*g->next_move);
      m = env.Step(*g->next_move).measurement;
    }
    EXPECT_TRUE(pick(0)->EndSearch(started->session_id, kRover).ok());
    return moves;
  }
  testing::RedisServer redis_;
  std::unique_ptr<server::RedisClient> client_;
  std::unique_ptr<SessionStore> store_;
};

TEST_F(SharedSessionsTest, AnyReplicaAnswersAnyCallWithTheMovesOfOneProcess) {
  for (const std::string policy : {"dqn", "bayes"}) {
    auto alone = Make();
    const std::vector<Move> expected = Play([&](int) { return alone.get(); }, policy, 5);
    auto a = Replica();
    auto b = Replica();
    auto c = Replica();
    SessionManager* replicas[] = {a.get(), b.get(), c.get()};
    // Round robin, and runs of calls on one replica while the others fall behind.
    EXPECT_EQ(Play([&](int i) { return replicas[i % 3]; }, policy, 5), expected) << policy;
    EXPECT_EQ(Play([&](int i) { return replicas[(i / 4) % 2]; }, policy, 5), expected) << policy;
    EXPECT_GT(a->rebuilt_sessions() + b->rebuilt_sessions() + c->rebuilt_sessions(), 0);
    // Copies left behind on the replicas that did not end the search go with the idle sweep.
    now_ += std::chrono::seconds(601);
    for (SessionManager* m : replicas) m->SweepIdle();
    EXPECT_EQ(a->live_sessions() + b->live_sessions() + c->live_sessions(), 0) << policy;
  }
}

TEST_F(SharedSessionsTest, ARetriedMeasurementIsAnsweredAgainAndNotTakenTwice) {
  auto a = Replica();
  auto b = Replica();
  const std::string id = a->StartSearch(Params("gradient"))->session_id;
  const Measurement first{{0, 0}, 30.0, 1.0};
  absl::StatusOr<GuidanceResult> g = a->Observe(id, kRover, first, 1);
  ASSERT_TRUE(g.ok()) << g.status();
  // The answer was lost: the client sends measurement 1 again, here and on another replica.
  for (SessionManager* m : {a.get(), b.get()}) {
    absl::StatusOr<GuidanceResult> again = m->Observe(id, kRover, first, 1);
    ASSERT_TRUE(again.ok()) << again.status();
    EXPECT_EQ(again->steps, g->steps);
    EXPECT_EQ(again->next_move, g->next_move);
  }
  absl::StatusOr<std::optional<SessionRecord>> record = store_->Load(id);
  ASSERT_TRUE(record.ok() && record->has_value());
  EXPECT_EQ((*record)->measurements.size(), 1u);
  const Measurement other{{0, 0}, 31.0, 1.0};
  absl::Status changed = b->Observe(id, kRover, other, 1).status();
  EXPECT_TRUE(absl::IsFailedPrecondition(changed)) << changed;
  absl::Status skipped = b->Observe(id, kRover, first, 3).status();
  EXPECT_TRUE(absl::IsFailedPrecondition(skipped)) << skipped;
  EXPECT_NE(skipped.message().find("send number 2"), std::string::npos) << skipped;
}

TEST_F(SharedSessionsTest, ARecordAnswersOnlyItsOwnerAndGoesWithTheSearch) {
  auto a = Replica();
  auto b = Replica();
  const std::string id = a->StartSearch(Params("gradient"))->session_id;
  const Measurement first{{0, 0}, 30.0, 1.0};
  EXPECT_TRUE(absl::IsNotFound(b->Observe(id, "mallory", first).status()));
  EXPECT_TRUE(absl::IsNotFound(b->EndSearch(id, "mallory").status()));
  ASSERT_TRUE(b->Observe(id, kRover, first).ok());
  absl::StatusOr<EndResult> ended = a->EndSearch(id, kRover);
  ASSERT_TRUE(ended.ok()) << ended.status();
  EXPECT_EQ(ended->steps, 0);
  EXPECT_TRUE(absl::IsNotFound(b->Observe(id, kRover, first).status()));
  EXPECT_FALSE(store_->Load(id)->has_value());
  EXPECT_EQ(a->live_sessions() + b->live_sessions(), 0);
}

TEST_F(SharedSessionsTest, WithoutRedisACallIsUnavailableAndChangesNothing) {
  auto a = Replica();
  const std::string id = a->StartSearch(Params("gradient"))->session_id;
  redis_.Kill();
  const Measurement first{{0, 0}, 30.0, 1.0};
  absl::Status s = a->Observe(id, kRover, first, 1).status();
  EXPECT_TRUE(absl::IsUnavailable(s)) << s;
  EXPECT_NE(s.message().find("shared session records"), std::string::npos) << s;
  EXPECT_TRUE(absl::IsUnavailable(a->StartSearch(Params("gradient")).status()));
  EXPECT_EQ(a->live_sessions(), 0);
}
}  // namespace
}  // namespace radsearch::planner
