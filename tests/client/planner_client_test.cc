#include "client/planner_client.h"

#include <gtest/gtest.h>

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

TEST(PlannerClientNoServerTest, AnUnreachableServerIsUnavailable) {
  PlannerClient c(MakeChannel("127.0.0.1:1"), 2.0);
  EXPECT_TRUE(absl::IsUnavailable(c.Health().status()));
  EXPECT_TRUE(absl::IsUnavailable(c.ListPolicies().status()));
}

}  // namespace
}  // namespace radsearch::client
