// The planner over real gRPC on 127.0.0.1 (port 0): every RPC and every error status.
#include "server/planner/planner_service.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <thread>

#include "client/planner_client.h"
#include "models/sim/scenarios.h"
#include "server/common/proto_convert.h"
#include "server/common/status_util.h"
#include "server/planner/planner_server.h"
#include "tests/support/captured_log.h"
#include "tests/support/loopback.h"
#include "tests/support/raw_call.h"
#include "tests/support/test_store.h"

namespace radsearch::planner {
namespace {

using server::AreaToProto;
using server::CellToProto;

class PlannerServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server::RefillAnswerLogBudgets();  // Each test's refusals are logged from a full budget.
    store_dir_ = testing::ShippedStoreCopy(dir_.str() + "/store");
    PlannerOptions o;
    o.store_dir = store_dir_;
    o.poll_seconds = 0.05;
    o.sessions.max_sessions = 100;
    server_ = testing::StartPlanner(o);
    channel_ = client::MakeChannel(testing::Loopback(server_->port()));
    client_ = std::make_unique<client::PlannerClient>(channel_);
  }
  static v1::StartSearchRequest Start(const Area& area = OneWallArea()) {
    v1::StartSearchRequest r;
    *r.mutable_area() = AreaToProto(area);
    *r.mutable_start() = CellToProto({0, 0});
    return r;
  }
  // A Survey stream with its search started: the StartSearchRequest written and answered.
  struct StartedSurvey {
    grpc::ClientContext ctx;
    std::unique_ptr<grpc::ClientReaderWriter<v1::SurveyRequest, v1::SurveyResponse>> stream;
    v1::SurveyResponse started;  // The answer to the start.
    bool ok = false;             // Whether the start was written and answered.
  };
  std::unique_ptr<StartedSurvey> StartSurvey() {
    auto s = std::make_unique<StartedSurvey>();
    s->stream = client_->planner().Survey(&s->ctx);
    v1::SurveyRequest req;
    *req.mutable_start() = Start();
    s->ok = s->stream->Write(req) && s->stream->Read(&s->started);
    return s;
  }
  // Waits until the registry has `n` versions loaded.
  void WaitForVersions(size_t n) {
    for (int i = 0; i < 250 && server_->registry().List().size() < n; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_EQ(server_->registry().List().size(), n);
  }
  testing::ScratchDir dir_;
  std::string store_dir_;
  std::unique_ptr<PlannerServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<client::PlannerClient> client_;
};

TEST_F(PlannerServiceTest, AWholeSearchOverUnaryCalls) {
  absl::StatusOr<v1::StartSearchResponse> s = client_->StartSearch(Start());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->policy(), "dqn");
  EXPECT_EQ(s->model(), kDefaultModelName);
  EXPECT_EQ(s->model_version(), 1);
  absl::StatusOr<v1::Guidance> g = client_->Observe(s->session_id(), {{0, 0}, 40, 1});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_NE(g->next_move(), v1::MOVE_UNSPECIFIED);
  EXPECT_EQ(g->steps(), 0);
  EXPECT_FALSE(g->source_reached());
  absl::StatusOr<v1::EndSearchResponse> e = client_->EndSearch(s->session_id(), true);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->steps(), 0);
  EXPECT_TRUE(e->refined());
}

TEST_F(PlannerServiceTest, RemoteSearchFindsTheSource) {
  client::RemoteSearchOptions o;
  absl::StatusOr<client::RemoteSearch> r =
      client::RunRemoteSearch(*client_, OneWallArea(), {{0, 0}, {8.2, 2.3}, 1000, 3}, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->record.found);
  EXPECT_TRUE(r->source_reached);
  ASSERT_TRUE(r->record.estimate.has_value());
  EXPECT_NEAR(r->record.estimate->position.x, 8.2, 0.3);
  EXPECT_EQ(server_->sessions().live_sessions(), 0);
}

TEST_F(PlannerServiceTest, EveryErrorHasItsStatus) {
  auto code = [](const absl::Status& s) { return s.code(); };
  v1::StartSearchRequest r = Start();
  r.clear_area();
  EXPECT_EQ(code(client_->StartSearch(r).status()), absl::StatusCode::kInvalidArgument);
  r = Start();
  r.mutable_area()->set_width(0);
  EXPECT_EQ(code(client_->StartSearch(r).status()), absl::StatusCode::kInvalidArgument);
  r = Start();
  *r.mutable_start() = CellToProto({5, 0});  // A wall.
  EXPECT_EQ(code(client_->StartSearch(r).status()), absl::StatusCode::kInvalidArgument);
  r = Start();
  r.set_policy("nope");
  EXPECT_EQ(code(client_->StartSearch(r).status()), absl::StatusCode::kNotFound);
  r = Start();
  r.set_model("nope");
  EXPECT_EQ(code(client_->StartSearch(r).status()), absl::StatusCode::kNotFound);
  r = Start();
  r.set_model_version(3);
  EXPECT_EQ(code(client_->StartSearch(r).status()), absl::StatusCode::kNotFound);

  EXPECT_EQ(code(client_->Observe("nope", {{0, 0}, 1, 1}).status()), absl::StatusCode::kNotFound);
  const std::string id = client_->StartSearch(Start())->session_id();
  EXPECT_EQ(code(client_->Observe(id, {{0, 0}, -5, 1}).status()),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(client_->Observe(id, {{0, 0}, 5, 0}).status()),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(client_->Observe(id, {{3, 3}, 5, 1}).status()),
            absl::StatusCode::kInvalidArgument);
  {
    grpc::ClientContext ctx;
    v1::ObserveRequest no_measurement;
    no_measurement.set_session_id(id);
    v1::Guidance g;
    EXPECT_EQ(client_->planner().Observe(&ctx, no_measurement, &g).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  EXPECT_EQ(code(client_->EndSearch("nope").status()), absl::StatusCode::kNotFound);
  // After the step limit: FAILED_PRECONDITION.
  r = Start(Area::Empty(10, 10));
  r.set_max_steps(1);
  r.set_policy("uniform1");
  const std::string short_id = client_->StartSearch(r)->session_id();
  absl::StatusOr<v1::Guidance> g = client_->Observe(short_id, {{0, 0}, 25, 1});
  ASSERT_TRUE(g.ok());
  const Cell next = Neighbor({0, 0}, *server::MoveFromProto(g->next_move()));
  g = client_->Observe(short_id, {next, 25, 1});
  ASSERT_TRUE(g.ok());
  EXPECT_TRUE(g->search_ended());
  EXPECT_EQ(g->next_move(), v1::MOVE_UNSPECIFIED);
  EXPECT_EQ(code(client_->Observe(short_id, {next, 25, 1}).status()),
            absl::StatusCode::kFailedPrecondition);
}

TEST_F(PlannerServiceTest, TheSessionCapAnswersResourceExhausted) {
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(client_->StartSearch(Start()).ok());
  EXPECT_TRUE(absl::IsResourceExhausted(client_->StartSearch(Start()).status()));
}

TEST_F(PlannerServiceTest, ListPoliciesServesNoEvaluationOnlyPolicy) {
  absl::StatusOr<v1::ListPoliciesResponse> r = client_->ListPolicies();
  ASSERT_TRUE(r.ok());
  std::set<std::string> names;
  for (const v1::PolicyInfo& p : r->policies()) {
    names.insert(p.name());
    EXPECT_EQ(p.uses_model(), p.name() == "dqn");
    EXPECT_EQ(p.takes_intensity_range(), p.name() == "bayes");
  }
  for (const char* want : {"dqn", "bayes", "gradient", "uniform1", "uniform2", "uniform3"}) {
    EXPECT_EQ(names.count(want), 1u) << want;
  }
  EXPECT_EQ(names.count("oracle"), 0u);
}

TEST_F(PlannerServiceTest, SurveyRunsASearchOnOneStream) {
  const std::unique_ptr<StartedSurvey> survey = StartSurvey();
  ASSERT_TRUE(survey->ok);
  ASSERT_TRUE(survey->started.has_started());
  EXPECT_EQ(survey->started.started().model_version(), 1);
  EXPECT_EQ(server_->sessions().live_sessions(), 1);
  auto& stream = survey->stream;
  v1::SurveyRequest req;
  v1::SurveyResponse resp;
  Cell at{0, 0};
  for (int i = 0; i < 3; ++i) {
    req.Clear();
    *req.mutable_measurement() = server::MeasurementToProto({at, 30, 1});
    ASSERT_TRUE(stream->Write(req));
    ASSERT_TRUE(stream->Read(&resp));
    ASSERT_TRUE(resp.has_guidance());
    EXPECT_EQ(resp.guidance().steps(), i);
    const Cell n = Neighbor(at, *server::MoveFromProto(resp.guidance().next_move()));
    if (OneWallArea().IsFree(n)) at = n;
  }
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_EQ(server_->sessions().live_sessions(), 0);  // The session ended with the stream.
}

TEST_F(PlannerServiceTest, SurveyErrorsEndTheStreamWithTheirStatus) {
  const testing::CapturedLog log;  // Each refusal is logged, with its session once it has one.
  {
    grpc::ClientContext ctx;
    auto stream = client_->planner().Survey(&ctx);
    v1::SurveyRequest req;
    *req.mutable_measurement() = server::MeasurementToProto({{0, 0}, 30, 1});
    stream->Write(req);
    v1::SurveyResponse resp;
    EXPECT_FALSE(stream->Read(&resp));
    EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_NE(log.text().find("[info] Survey from ipv4:127.0.0.1:"), std::string::npos)
        << log.text();
  }
  {
    const std::unique_ptr<StartedSurvey> survey = StartSurvey();
    ASSERT_TRUE(survey->ok);
    v1::SurveyRequest req;
    *req.mutable_measurement() = server::MeasurementToProto({{4, 4}, 30, 1});
    survey->stream->Write(req);
    v1::SurveyResponse resp;
    EXPECT_FALSE(survey->stream->Read(&resp));
    EXPECT_EQ(survey->stream->Finish().error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(log.text().find("Survey of session '" + survey->started.started().session_id() +
                              "' from ipv4:127.0.0.1:"),
              std::string::npos)
        << log.text();
    EXPECT_NE(log.text().find("refused: INVALID_ARGUMENT: the first measurement must be at the "
                              "start node (0, 0), not (4, 4)"),
              std::string::npos)
        << log.text();
  }
  EXPECT_EQ(server_->sessions().live_sessions(), 0);
}

// Seeded random requests, most of them sound and some with a wild field (sizes, nodes,
// numbers at and beyond their limits, NaN, infinities): each is answered with a result or a
// status that blames the request, the guidance stays finite, and nothing is left behind.
TEST_F(PlannerServiceTest, RandomRequestsAreAnsweredAndBreakNothing) {
  std::mt19937_64 rng(1);
  auto chance = [&rng](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  auto pick = [&rng](const auto& values) {
    return values[std::uniform_int_distribution<size_t>(0, std::size(values) - 1)(rng)];
  };
  const double inf = std::numeric_limits<double>::infinity();
  const int wild_ints[] = {-2147483647 - 1, -1, 0, 1, 2, 9, 10, 11, 63, 64, 65, 2147483647};
  const double wild_doubles[] = {0.0,          -0.0, -1.0, 1e-300,   1e300,
                                 std::nan(""), inf,  -inf, 3600.0001};
  const char* policies[] = {"", "dqn", "bayes", "bayes", "gradient", "uniform1", "oracle", "nope"};
  auto wild_int = [&](int usual) { return chance(0.05) ? pick(wild_ints) : usual; };
  auto wild_double = [&](double usual) { return chance(0.05) ? pick(wild_doubles) : usual; };
  const std::set<absl::StatusCode> blames_the_request = {absl::StatusCode::kInvalidArgument,
                                                         absl::StatusCode::kNotFound,
                                                         absl::StatusCode::kFailedPrecondition};
  const std::pair<int, int> moves[] = {{0, 0}, {0, 1}, {0, -1}, {-1, 0}, {1, 0}};
  int started = 0, guided = 0;
  for (int i = 0; i < 150; ++i) {
    v1::StartSearchRequest r = Start(Area::Empty(10, 10));
    r.mutable_area()->set_width(wild_int(10));
    r.mutable_area()->set_height(wild_int(10));
    for (int w = chance(0.3) ? 3 : 0; w > 0; --w) {
      *r.mutable_area()->add_walls() = CellToProto({wild_int(4 + w), wild_int(5)});
    }
    *r.mutable_start() = CellToProto({wild_int(0), wild_int(0)});
    r.set_policy(pick(policies));
    r.set_model_version(wild_int(0));
    r.set_background_cps(wild_double(0.0));
    r.set_max_steps(wild_int(0));
    r.set_min_intensity_cps(wild_double(0.0));
    r.set_max_intensity_cps(wild_double(0.0));
    absl::StatusOr<v1::StartSearchResponse> s = client_->StartSearch(r);
    if (!s.ok()) {
      EXPECT_TRUE(blames_the_request.count(s.status().code())) << s.status() << "\n"
                                                               << r.DebugString();
      continue;
    }
    ++started;
    Cell at = server::CellFromProto(r.start());
    for (int k = 0; k < 10; ++k) {
      const Measurement m{{wild_int(at.x), wild_int(at.y)},
                          wild_double(static_cast<double>(rng() % 3000)),
                          wild_double(1.0)};
      absl::StatusOr<v1::Guidance> g = client_->Observe(s->session_id(), m);
      if (!g.ok()) {
        EXPECT_TRUE(blames_the_request.count(g.status().code())) << g.status();
        continue;
      }
      ++guided;
      for (double v : {g->estimate().x(), g->estimate().y(), g->estimate().intensity(),
                       g->source_probability()}) {
        EXPECT_FALSE(std::isnan(v)) << g->DebugString();
      }
      const auto [dx, dy] = moves[g->next_move()];
      at = {m.position.x + dx, m.position.y + dy};
    }
    EXPECT_TRUE(client_->EndSearch(s->session_id(), chance(0.5)).ok());
  }
  EXPECT_GT(started, 50);
  EXPECT_GT(guided, 200);
  EXPECT_EQ(server_->sessions().live_sessions(), 0);
  // And a sound search still runs to its end.
  client::RemoteSearchOptions o;
  EXPECT_TRUE(
      client::RunRemoteSearch(*client_, OneWallArea(), {{0, 0}, {8.2, 2.3}, 1000, 3}, o).ok());
}

// An operator reading the planner's log sees every refused call: what, from where, and why.
TEST_F(PlannerServiceTest, RefusedCallsAreLoggedWithTheClientAndTheReason) {
  const testing::CapturedLog log;
  v1::StartSearchRequest r = Start();
  *r.mutable_start() = CellToProto({5, 0});  // A wall.
  EXPECT_FALSE(client_->StartSearch(r).ok());
  EXPECT_NE(log.text().find("[info] StartSearch from ipv4:127.0.0.1:"), std::string::npos)
      << log.text();
  EXPECT_NE(log.text().find(" refused: INVALID_ARGUMENT: start (5, 0) is a wall"),
            std::string::npos)
      << log.text();

  EXPECT_FALSE(client_->Observe("gone", {{0, 0}, 30, 1}).ok());
  EXPECT_NE(log.text().find("Observe of session 'gone' from ipv4:127.0.0.1:"), std::string::npos)
      << log.text();
  EXPECT_NE(log.text().find("refused: NOT_FOUND: no live session 'gone'"), std::string::npos)
      << log.text();
}

TEST_F(PlannerServiceTest, BytesThatAreNotARequestAreInvalidArgumentAndLogged) {
  const testing::CapturedLog log;
  for (const char* method :
       {"/radsearch.v1.SearchPlanner/StartSearch", "/radsearch.v1.SearchPlanner/Observe",
        "/radsearch.v1.SearchPlanner/EndSearch", "/radsearch.v1.SearchPlanner/ListPolicies",
        "/radsearch.v1.ModelRegistry/ListModels", "/radsearch.v1.ModelRegistry/GetModel"}) {
    const grpc::Status s = testing::RawUnary(channel_, method, testing::kNotAMessage);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << method;
    EXPECT_NE(s.error_message().find("the request (4 bytes) is not a radsearch.v1."),
              std::string::npos)
        << method << ": " << s.error_message();
  }
  EXPECT_NE(log.text().find("StartSearch from ipv4:127.0.0.1:"), std::string::npos) << log.text();
  EXPECT_NE(log.text().find("refused: INVALID_ARGUMENT: the request (4 bytes) is not a "
                            "radsearch.v1.StartSearchRequest"),
            std::string::npos)
      << log.text();
  // The planner serves on.
  EXPECT_TRUE(client_->StartSearch(Start()).ok());
}

TEST_F(PlannerServiceTest, ACorruptSurveyMessageEndsTheStreamWithInvalidArgument) {
  testing::RawStream survey(channel_, "/radsearch.v1.SearchPlanner/Survey");
  v1::SurveyRequest start;
  *start.mutable_start() = Start();
  ASSERT_TRUE(survey.Write(start.SerializeAsString()));
  grpc::ByteBuffer started;
  ASSERT_TRUE(survey.Read(&started));
  EXPECT_EQ(server_->sessions().live_sessions(), 1);
  ASSERT_TRUE(survey.Write(testing::kNotAMessage));
  grpc::ByteBuffer none;
  EXPECT_FALSE(survey.Read(&none));
  const grpc::Status s = survey.Finish();
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  EXPECT_NE(s.error_message().find("is not a radsearch.v1.SurveyRequest"), std::string::npos)
      << s.error_message();
  EXPECT_EQ(server_->sessions().live_sessions(), 0);  // Its session ended with it.
}

TEST(PlannerHeavyDecisionsTest, AFullHeavyQueueRefusesHeavyDecisionsOnly) {
  PlannerOptions o;
  o.max_queued_heavy = 0;  // Every heavy decision finds the queue full.
  std::unique_ptr<PlannerServer> server = testing::StartPlanner(o);
  client::PlannerClient c(client::MakeChannel(testing::Loopback(server->port())));
  v1::StartSearchRequest r;
  *r.mutable_area() = AreaToProto(Area::Empty(10, 10));
  r.set_policy("bayes");
  absl::StatusOr<v1::StartSearchResponse> bayes = c.StartSearch(r);
  ASSERT_TRUE(bayes.ok()) << bayes.status();
  const absl::Status full = c.Observe(bayes->session_id(), {{0, 0}, 30, 1}).status();
  EXPECT_TRUE(absl::IsResourceExhausted(full)) << full;
  EXPECT_NE(full.message().find("heavy decisions"), std::string::npos) << full;
  r.set_policy("gradient");
  absl::StatusOr<v1::StartSearchResponse> cheap = c.StartSearch(r);
  ASSERT_TRUE(cheap.ok());
  EXPECT_TRUE(c.Observe(cheap->session_id(), {{0, 0}, 30, 1}).ok());
}

TEST_F(PlannerServiceTest, HeavyDecisionsAreAnsweredFromTheirPool) {
  v1::StartSearchRequest r = Start();
  r.set_policy("bayes");
  absl::StatusOr<v1::StartSearchResponse> s = client_->StartSearch(r);
  ASSERT_TRUE(s.ok()) << s.status();
  absl::StatusOr<v1::Guidance> g = client_->Observe(s->session_id(), {{0, 0}, 30, 1});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_NE(g->next_move(), v1::MOVE_UNSPECIFIED);
  // And on a Survey stream.
  grpc::ClientContext ctx;
  auto stream = client_->planner().Survey(&ctx);
  v1::SurveyRequest req;
  *req.mutable_start() = r;
  v1::SurveyResponse resp;
  ASSERT_TRUE(stream->Write(req) && stream->Read(&resp));
  req.Clear();
  *req.mutable_measurement()->mutable_position() = CellToProto({0, 0});
  req.mutable_measurement()->set_counts(30);
  req.mutable_measurement()->set_dwell_seconds(1);
  ASSERT_TRUE(stream->Write(req) && stream->Read(&resp));
  EXPECT_TRUE(resp.has_guidance());
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

TEST_F(PlannerServiceTest, AStoppingPlannerEndsItsSurveysWithUnavailable) {
  const std::unique_ptr<StartedSurvey> survey = StartSurvey();
  ASSERT_TRUE(survey->ok);
  ASSERT_EQ(server_->sessions().live_sessions(), 1);
  auto& stream = survey->stream;
  v1::SurveyResponse resp;
  // The stream is open and the server waits for its next measurement: stopping ends it
  // with a status that asks for the search again, instead of leaving it to the server's
  // shutdown grace, at whose end gRPC cancels it.
  std::thread stop([this] { server_->Shutdown(); });
  EXPECT_FALSE(stream->Read(&resp));
  const grpc::Status end = stream->Finish();
  stop.join();
  EXPECT_EQ(end.error_code(), grpc::StatusCode::UNAVAILABLE) << end.error_message();
  EXPECT_NE(end.error_message().find("shutting down"), std::string::npos) << end.error_message();
  EXPECT_EQ(server_->sessions().live_sessions(), 0);
}

TEST_F(PlannerServiceTest, StoppingEndsSurveysThatAreInTheMiddleOfAnAnswer) {
  // Sixteen streams measure as fast as they can while the planner stops: each one ends
  // once, with the shutdown status, whether its stream waited for a measurement, was
  // computing an answer or writing it.
  constexpr int kStreams = 16;
  std::vector<grpc::Status> ends(kStreams);
  std::atomic<int> tried{0}, started{0};
  std::vector<std::thread> threads;
  threads.reserve(kStreams);
  for (int i = 0; i < kStreams; ++i) {
    threads.emplace_back([&, i] {
      const std::unique_ptr<StartedSurvey> survey = StartSurvey();
      ++tried;
      if (survey->ok) {
        ++started;
        v1::SurveyRequest req;
        *req.mutable_measurement() = server::MeasurementToProto({{0, 0}, 30, 1});
        v1::SurveyResponse resp;
        while (survey->stream->Write(req) && survey->stream->Read(&resp)) {
        }
      }
      ends[i] = survey->stream->Finish();
    });
  }
  while (tried < kStreams) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(started, kStreams);
  server_->Shutdown();
  for (std::thread& t : threads) t.join();
  for (const grpc::Status& end : ends) {
    EXPECT_EQ(end.error_code(), grpc::StatusCode::UNAVAILABLE) << end.error_message();
    EXPECT_NE(end.error_message().find("shutting down"), std::string::npos) << end.error_message();
  }
  EXPECT_EQ(server_->sessions().live_sessions(), 0);
}

TEST_F(PlannerServiceTest, SixtyFourConcurrentSearches) {
  testing::ShippedStoreCopy(store_dir_, kPaperModelName);
  WaitForVersions(2);
  std::vector<std::thread> threads;
  threads.reserve(64);
  std::atomic<int> reached{0}, failed{0};  // reached: declared, and truly within reach.
  for (int i = 0; i < 64; ++i) {
    threads.emplace_back([&, i] {
      client::PlannerClient c(channel_);
      const TestScenarios sc(Area::Empty(10, 10), {0, 0}, 2000);
      const Scenario s = sc.Generate(static_cast<std::uint64_t>(i));
      client::RemoteSearchOptions o;
      o.refine_estimate = false;
      // The paper's model, whose session keeps the running estimate of its own: its rule stops
      // on nearly every search within the 100 moves (the stop from dqn-sites's node-level
      // posterior fires later: docs/navigator.md).
      o.model = kPaperModelName;
      absl::StatusOr<client::RemoteSearch> r = client::RunRemoteSearch(c, s.area, s.spec, o);
      if (!r.ok()) {
        ++failed;
      } else if (r->source_reached && r->final_distance <= 0.75) {
        ++reached;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(failed.load(), 0);
  EXPECT_GE(reached.load(), 60);
  EXPECT_EQ(server_->sessions().live_sessions(), 0);
}

TEST_F(PlannerServiceTest, NewVersionsServeNewSessionsOnly) {
  const std::string old_id = client_->StartSearch(Start())->session_id();
  ASSERT_TRUE(ModelStore(store_dir_).Publish(kDefaultModelName, *LoadDefaultModel(), {}).ok());
  WaitForVersions(2);
  absl::StatusOr<v1::StartSearchResponse> fresh = client_->StartSearch(Start());
  EXPECT_EQ(fresh->model_version(), 2);
  EXPECT_TRUE(client_->Observe(old_id, {{0, 0}, 30, 1}).ok());
  // The registry lists both; the newest general version is the default.
  absl::StatusOr<v1::ListModelsResponse> models = client_->ListModels();
  ASSERT_EQ(models->models_size(), 2);
  EXPECT_FALSE(models->models(0).is_default());
  EXPECT_TRUE(models->models(1).is_default());
}

TEST_F(PlannerServiceTest, ACorruptVersionIsSkipped) {
  absl::StatusOr<ModelVersion> v =
      ModelStore(store_dir_).Publish(kDefaultModelName, *LoadDefaultModel(), {});
  ASSERT_TRUE(v.ok());
  std::ofstream(v->dir + "/" + ModelStore::kWeightsFile, std::ios::trunc) << "not a model";
  // A good version after it is picked up; the corrupt one is never served.
  ASSERT_TRUE(ModelStore(store_dir_).Publish(kDefaultModelName, *LoadDefaultModel(), {}).ok());
  WaitForVersions(2);
  EXPECT_EQ(client_->StartSearch(Start())->model_version(), 3);
  v1::StartSearchRequest r = Start();
  r.set_model_version(2);
  EXPECT_TRUE(absl::IsNotFound(client_->StartSearch(r).status()));
}

TEST_F(PlannerServiceTest, RegistryCalls) {
  absl::StatusOr<v1::ListModelsResponse> models = client_->ListModels();
  ASSERT_TRUE(models.ok());
  ASSERT_EQ(models->models_size(), 1);
  const v1::ModelInfo& m = models->models(0);
  EXPECT_EQ(m.name(), kDefaultModelName);
  EXPECT_TRUE(m.is_default());
  EXPECT_EQ(m.input_width(), 64);  // The largest area the default model takes.
  EXPECT_FALSE(m.evaluation_json().empty());
  absl::StatusOr<v1::ModelInfo> got = client_->GetModel("", 0);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->version(), 1);
  EXPECT_TRUE(absl::IsNotFound(client_->GetModel("nope", 0).status()));
  EXPECT_TRUE(absl::IsNotFound(client_->GetModel(kDefaultModelName, 5).status()));
  const absl::Status negative = client_->GetModel(kDefaultModelName, -1).status();
  EXPECT_TRUE(absl::IsInvalidArgument(negative)) << negative;
  EXPECT_EQ(negative.message(), "version must be >= 0 (0 = the newest), got -1");
}

}  // namespace
}  // namespace radsearch::planner
