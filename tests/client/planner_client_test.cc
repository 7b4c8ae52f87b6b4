#include "client/planner_client.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "models/sim/scenarios.h"
#include "server/planner/planner_server.h"
#include "tests/support/loopback.h"
#include "tests/support/test_store.h"

namespace radsearch::client {
namespace {

class PlannerClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = testing::StartPlanner();
    client_ = std::make_unique<PlannerClient>(MakeChannel(testing::Loopback(server_->port())));
  }
  std::unique_ptr<planner::PlannerServer> server_;
  std::unique_ptr<PlannerClient> client_;
};

TEST_F(PlannerClientTest, HealthAndPolicies) {
  EXPECT_EQ(*client_->Health(), "SERVING");
  absl::StatusOr<v1::ListPoliciesResponse> p = client_->ListPolicies();
  ASSERT_TRUE(p.ok());
  EXPECT_GE(p->policies_size(), 6);
}

TEST_F(PlannerClientTest, RemoteSearchReportsEveryStep) {
  int steps_seen = 0;
  RemoteSearchOptions o;
  o.policy = "bayes";
  absl::StatusOr<RemoteSearch> r =
      RunRemoteSearch(*client_, OneWallArea(), {{0, 0}, {7.0, 1.0}, 2000, 4}, o,
                      [&steps_seen](const std::vector<Measurement>& path, const v1::Guidance& g) {
                        EXPECT_EQ(static_cast<int>(path.size()), g.steps() + 1);
                        ++steps_seen;
                      });
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->record.policy, "bayes");
  EXPECT_EQ(steps_seen, r->record.steps + 1);
  EXPECT_TRUE(r->record.found);
  EXPECT_GE(r->record.steps, r->record.oracle_steps);
  EXPECT_TRUE(r->started.model().empty());
}

TEST_F(PlannerClientTest, ServerErrorsComeBackAsTheirStatus) {
  RemoteSearchOptions o;
  o.policy = "teleport";
  EXPECT_TRUE(absl::IsNotFound(
      RunRemoteSearch(*client_, OneWallArea(), {{0, 0}, {7.0, 1.0}, 2000, 4}, o).status()));
  EXPECT_TRUE(absl::IsNotFound(client_->GetModel("nope", 0).status()));
  // The intensity range reaches the planner: an empty one is refused there.
  o.policy = "bayes";
  o.min_intensity_cps = 2000;
  o.max_intensity_cps = 1000;
  EXPECT_TRUE(absl::IsInvalidArgument(
      RunRemoteSearch(*client_, OneWallArea(), {{0, 0}, {7.0, 1.0}, 2000, 4}, o).status()));
  // The simulator refuses an impossible episode before any call.
  EXPECT_TRUE(absl::IsInvalidArgument(
      RunRemoteSearch(*client_, OneWallArea(), {{5, 0}, {7.0, 1.0}, 2000, 4}, {}).status()));
}

// Measures the background everywhere; its second answer is refused with DATA_LOSS.
class RefusesItsSecondAnswer final : public Detector {
 public:
  absl::StatusOr<Measurement> First() override { return Measurement{{0, 0}, 25.0, 1.0}; }
  absl::StatusOr<std::optional<Measurement>> Next(Move move) override {
    at_ = Neighbor(at_, move);
    return std::optional<Measurement>(Measurement{at_, 25.0, 1.0});
  }
  absl::Status Answered(const Measurement&) override {
    return ++answers_ == 2 ? absl::DataLossError("not kept") : absl::OkStatus();
  }
  int answers_ = 0;

 private:
  Cell at_{0, 0};
};

TEST_F(PlannerClientTest, ADetectorThatRefusesAnAnswerEndsTheSearch) {
  RefusesItsSecondAnswer detector;
  RemoteSearchOptions o;
  o.policy = "bayes";
  int steps_seen = 0;
  absl::StatusOr<DetectorSearch> r = RunDetectorSearch(
      *client_, OneWallArea(), {0, 0}, detector, o,
      [&steps_seen](const std::vector<Measurement>&, const v1::Guidance&) { ++steps_seen; });
  EXPECT_TRUE(absl::IsDataLoss(r.status())) << r.status();
  EXPECT_EQ(detector.answers_, 2);
  EXPECT_EQ(steps_seen, 1);  // The refused answer is not shown.
}

// Measures the background at the start only; keeps the session's start, or refuses it.
class KeepsItsStart final : public Detector {
 public:
  explicit KeepsItsStart(bool refuse) : refuse_(refuse) {}
  absl::Status Started(const v1::StartSearchResponse& started) override {
    started_.push_back(started);
    return refuse_ ? absl::DataLossError("cannot keep it") : absl::OkStatus();
  }
  absl::StatusOr<Measurement> First() override {
    ++firsts_;
    return Measurement{{0, 0}, 25.0, 1.0};
  }
  absl::StatusOr<std::optional<Measurement>> Next(Move) override {
    return std::optional<Measurement>();
  }
  std::vector<v1::StartSearchResponse> started_;
  int firsts_ = 0;

 private:
  bool refuse_;
};

TEST_F(PlannerClientTest, ADetectorSeesTheModelVersionItsSearchIsPinnedToBeforeMeasuring) {
  KeepsItsStart keeps(false);
  absl::StatusOr<DetectorSearch> r = RunDetectorSearch(*client_, OneWallArea(), {0, 0}, keeps, {});
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(keeps.started_.size(), 1u);
  EXPECT_EQ(keeps.started_[0].model(), r->started.model());
  EXPECT_EQ(keeps.started_[0].model_version(), r->started.model_version());
  EXPECT_GT(keeps.started_[0].model_version(), 0);
  // A refusal ends the search before the first measurement.
  KeepsItsStart refuses(true);
  r = RunDetectorSearch(*client_, OneWallArea(), {0, 0}, refuses, {});
  EXPECT_TRUE(absl::IsDataLoss(r.status())) << r.status();
  EXPECT_EQ(refuses.firsts_, 0);
}

// The cells a search measured at, in order.
std::vector<Cell> Cells(const RemoteSearch& r) {
  std::vector<Cell> cells;
  for (const Measurement& m : r.record.path) cells.push_back(m.position);
  return cells;
}

class PlannerRestartTest : public PlannerClientTest {
 protected:
  // Stops the planner, losing every live session, and starts a new one on the same port
  // after `down_seconds` (in the background when that is not 0).
  void RestartPlanner(double down_seconds) {
    const int port = server_->port();
    server_.reset();
    auto start = [this, port, down_seconds] {
      std::this_thread::sleep_for(std::chrono::duration<double>(down_seconds));
      planner::PlannerOptions po;
      po.listen = testing::Loopback(port);
      absl::StatusOr<std::unique_ptr<planner::PlannerServer>> s =
          planner::PlannerServer::Create(po);
      ASSERT_TRUE(s.ok()) << s.status();
      server_ = *std::move(s);
    };
    if (down_seconds == 0) {
      start();
    } else {
      restarter_ = std::thread(start);
    }
  }
  void TearDown() override {
    if (restarter_.joinable()) restarter_.join();
  }
  // A search for kSpec that restarts the planner after its `at`-th answer.
  absl::StatusOr<RemoteSearch> SearchWithRestart(const RemoteSearchOptions& o, int at,
                                                 double down_seconds) {
    int answers = 0;
    return RunRemoteSearch(*client_, OneWallArea(), kSpec, o,
                           [&](const std::vector<Measurement>&, const v1::Guidance&) {
                             if (++answers == at) RestartPlanner(down_seconds);
                           });
  }
  static constexpr EpisodeSpec kSpec{{0, 0}, {7.0, 1.0}, 2000, 4};
  std::thread restarter_;
};

TEST_F(PlannerRestartTest, ASearchResumesWithTheSameMovesAfterThePlannerRestarts) {
  for (const char* policy : {"bayes", "dqn"}) {
    RemoteSearchOptions o;
    o.policy = policy;
    absl::StatusOr<RemoteSearch> plain = RunRemoteSearch(*client_, OneWallArea(), kSpec, o);
    ASSERT_TRUE(plain.ok()) << plain.status();
    EXPECT_EQ(plain->resumed, 0);
    ASSERT_GT(plain->record.steps, 4);
    absl::StatusOr<RemoteSearch> r = SearchWithRestart(o, 4, 0);
    ASSERT_TRUE(r.ok()) << policy << ": " << r.status();
    EXPECT_EQ(r->resumed, 1) << policy;
    // The new session replayed the measurements and then guided as the lost one would have.
    EXPECT_EQ(Cells(*r), Cells(*plain)) << policy;
    EXPECT_EQ(r->record.found, plain->record.found);
    EXPECT_EQ(r->started.model(), plain->started.model());
    EXPECT_EQ(r->started.model_version(), plain->started.model_version());
  }
}

TEST_F(PlannerRestartTest, ASearchWaitsForAPlannerThatIsDownAWhile) {
  RemoteSearchOptions o;
  o.policy = "bayes";
  absl::StatusOr<RemoteSearch> plain = RunRemoteSearch(*client_, OneWallArea(), kSpec, o);
  ASSERT_TRUE(plain.ok()) << plain.status();
  absl::StatusOr<RemoteSearch> r = SearchWithRestart(o, 3, 0.5);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->resumed, 1);
  EXPECT_EQ(Cells(*r), Cells(*plain));
}

TEST_F(PlannerRestartTest, ARestartAfterTheLastAnswerStillGivesTheFinalEstimate) {
  RemoteSearchOptions o;
  o.policy = "bayes";
  absl::StatusOr<RemoteSearch> plain = RunRemoteSearch(*client_, OneWallArea(), kSpec, o);
  ASSERT_TRUE(plain.ok()) << plain.status();
  ASSERT_TRUE(plain->record.estimate.has_value());
  // The planner is gone when EndSearch asks it for the final estimate.
  absl::StatusOr<RemoteSearch> r = SearchWithRestart(o, plain->record.steps + 1, 0);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->resumed, 1);
  EXPECT_EQ(Cells(*r), Cells(*plain));
  ASSERT_TRUE(r->record.estimate.has_value());
  EXPECT_DOUBLE_EQ(r->record.estimate->position.x, plain->record.estimate->position.x);
  EXPECT_DOUBLE_EQ(r->record.estimate->position.y, plain->record.estimate->position.y);
  EXPECT_DOUBLE_EQ(r->record.estimate->intensity_cps, plain->record.estimate->intensity_cps);
  EXPECT_TRUE(r->source_reached);
}

TEST_F(PlannerRestartTest, WithoutResumingALostSessionIsAnError) {
  RemoteSearchOptions o;
  o.policy = "bayes";
  o.resume_seconds = 0;
  EXPECT_TRUE(absl::IsNotFound(SearchWithRestart(o, 3, 0).status()));
}

TEST(PlannerClientNoServerTest, AnUnreachableServerIsUnavailable) {
  PlannerClient c(MakeChannel("127.0.0.1:1"), 2.0);
  EXPECT_TRUE(absl::IsUnavailable(c.Health().status()));
  EXPECT_TRUE(absl::IsUnavailable(c.ListPolicies().status()));
}

}  // namespace
}  // namespace radsearch::client
