#include "client/call.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <string>

#include "radsearch/v1/radsearch.grpc.pb.h"
#include "server/planner/planner_server.h"
#include "tests/support/loopback.h"
#include "tests/support/test_store.h"

namespace radsearch::client {
namespace {

constexpr const char* kBackupPoll = "GRPC_CLIENT_CHANNEL_BACKUP_POLL_INTERVAL_MS";

TEST(CallTest, IdleConnectionsArePolledAsAskedUnlessTheEnvironmentSaysOtherwise) {
  unsetenv(kBackupPoll);
  PollIdleConnectionsEvery(100);
  ASSERT_NE(getenv(kBackupPoll), nullptr);
  EXPECT_EQ(std::string(getenv(kBackupPoll)), "100");
  setenv(kBackupPoll, "2500", 1);
  PollIdleConnectionsEvery(100);
  EXPECT_EQ(std::string(getenv(kBackupPoll)), "2500");
  unsetenv(kBackupPoll);
}

TEST(CallTest, AUnaryCallGivesTheResponseOrTheServersStatus) {
  std::unique_ptr<planner::PlannerServer> server = testing::StartPlanner();
  std::unique_ptr<v1::ModelRegistry::Stub> stub =
      v1::ModelRegistry::NewStub(MakeChannel(testing::Loopback(server->port())));
  absl::StatusOr<v1::ListModelsResponse> models =
      UnaryCall<v1::ListModelsResponse>(5.0, [&](grpc::ClientContext* c, auto* out) {
        return stub->ListModels(c, v1::ListModelsRequest(), out);
      });
  ASSERT_TRUE(models.ok()) << models.status();
  EXPECT_GT(models->models_size(), 0);
  v1::GetModelRequest unknown;
  unknown.set_name("no-such-model");
  absl::StatusOr<v1::ModelInfo> info = UnaryCall<v1::ModelInfo>(
      5.0, [&](grpc::ClientContext* c, auto* out) { return stub->GetModel(c, unknown, out); });
  EXPECT_TRUE(absl::IsNotFound(info.status())) << info.status();
}

}  // namespace
}  // namespace radsearch::client
