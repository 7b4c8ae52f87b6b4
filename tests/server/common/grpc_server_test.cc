#include "server/common/grpc_server.h"

#include <grpc/grpc.h>
#include <grpc/support/log.h>
#include <gtest/gtest.h>
#include <sched.h>

#include <chrono>
#include <string>
#include <thread>

#include "client/planner_client.h"
#include "server/common/status_util.h"
#include "tests/support/captured_log.h"

namespace radsearch::server {
namespace {

TEST(GrpcServerTest, PicksAPortAndReportsHealth) {
  GrpcServerOptions o;
  o.listen = "127.0.0.1:0";
  absl::StatusOr<std::unique_ptr<GrpcServer>> s = GrpcServer::Start(o);
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_GT((*s)->port(), 0);
  client::PlannerClient c(client::MakeChannel("127.0.0.1:" + std::to_string((*s)->port())));
  EXPECT_EQ(*c.Health(), "NOT_SERVING");
  (*s)->SetServing(true, {"radsearch.v1.Example"});
  EXPECT_EQ(*c.Health(), "SERVING");
  EXPECT_EQ(*c.Health("radsearch.v1.Example"), "SERVING");
  EXPECT_TRUE(absl::IsNotFound(c.Health("no.such.Service").status()));
  (*s)->Shutdown();
  (*s)->Shutdown();  // Twice is fine.
}

TEST(GrpcServerTest, ABusyPortIsAnError) {
  GrpcServerOptions o;
  o.listen = "127.0.0.1:0";
  absl::StatusOr<std::unique_ptr<GrpcServer>> first = GrpcServer::Start(o);
  ASSERT_TRUE(first.ok());
  o.listen = "127.0.0.1:" + std::to_string((*first)->port());
  absl::StatusOr<std::unique_ptr<GrpcServer>> second = GrpcServer::Start(o);
  EXPECT_FALSE(second.ok());
}

TEST(GrpcServerTest, CpuLists) {
  EXPECT_TRUE(absl::IsInvalidArgument(PinToCpus("x")));
  EXPECT_TRUE(absl::IsInvalidArgument(PinToCpus("3-1")));
  EXPECT_TRUE(absl::IsInvalidArgument(PinToCpus("4096")));
  EXPECT_TRUE(absl::IsInvalidArgument(PinToCpus("-1")));
  // All CPUs of this machine: a valid list that changes nothing.
  const int n = static_cast<int>(std::thread::hardware_concurrency());
  EXPECT_TRUE(PinToCpus("0-" + std::to_string(n - 1)).ok());
  cpu_set_t set;
  ASSERT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
  EXPECT_EQ(CPU_COUNT(&set), n);
}

TEST(GrpcServerTest, ServerFlags) {
  CLI::App app;
  std::string listen = "127.0.0.1:1";
  ServerTls tls;
  std::string auth_file;
  ServerFlags flags;
  AddServerFlags(app, &listen, &tls, &auth_file, &flags);
  const char* argv[] = {"server", "--listen",    "127.0.0.1:0", "--log-level",
                        "warn",   "--cpus",      "0",           "--tls-cert",
                        "s.pem",  "--tls-key",   "s.key",       "--tls-client-ca",
                        "ca.pem", "--auth-file", "auth.json"};
  app.parse(15, const_cast<char**>(argv));
  EXPECT_EQ(listen, "127.0.0.1:0");
  EXPECT_EQ(auth_file, "auth.json");
  EXPECT_EQ(tls.cert_file, "s.pem");
  EXPECT_EQ(tls.key_file, "s.key");
  EXPECT_EQ(tls.client_ca_file, "ca.pem");
  EXPECT_EQ(flags.log_level, "warn");
  EXPECT_EQ(flags.cpus, "0");
  // A server that cannot start is exit code 1; bad flags are 2.
  ServerFlags bad;
  bad.log_level = "loud";
  EXPECT_EQ(ServeUntilSignal<GrpcServer>(
                "test", bad, [] { return GrpcServer::Start({}); },
                [](GrpcServer&) { return std::string(); }),
            2);
  GrpcServerOptions busy;
  busy.listen = "256.1.1.1:0";
  EXPECT_EQ(ServeUntilSignal<GrpcServer>(
                "test", ServerFlags(), [&busy] { return GrpcServer::Start(busy); },
                [](GrpcServer&) { return std::string(); }),
            1);
  SetLogLevel("info").IgnoreError();
}

TEST(GrpcServerTest, LogLevels) {
  EXPECT_TRUE(SetLogLevel("debug").ok());
  EXPECT_TRUE(SetLogLevel("off").ok());
  EXPECT_TRUE(absl::IsInvalidArgument(SetLogLevel("loud")));
  EXPECT_TRUE(SetLogLevel("info").ok());
}

TEST(GrpcServerTest, GrpcLogLinesGoThroughSpdlogOrNowhere) {
  const testing::CapturedLog log;
  LogGrpcThroughSpdlog();
  grpc_init();  // gRPC reads its log verbosity here; a server's start calls it.
  gpr_log(GPR_ERROR, "handshake failed: %s", "certificate verify failed");
  EXPECT_NE(log.text().find("[error] grpc: handshake failed: certificate verify failed ("),
            std::string::npos)
      << log.text();
  SilenceGrpcLogs();
  gpr_log(GPR_ERROR, "dropped");
  EXPECT_EQ(log.text().find("dropped"), std::string::npos) << log.text();
  grpc_shutdown();
}

// Refusals past AnswerStatus's burst, with no call after them that could report them.
void FloodPastTheLogBurst(int past) {
  RefillAnswerLogBudgets();
  const grpc::ServerContext ctx;
  for (int i = 0; i < kAnswerLogBurst + past; ++i) {
    AnswerStatus("Observe", ctx, absl::NotFoundError("no session 'x'"));
  }
}

TEST(GrpcServerTest, ARunningServerReportsTheCallsAFloodLeftUnlogged) {
  const testing::CapturedLog log;
  GrpcServerOptions o;
  o.listen = "127.0.0.1:0";
  o.unlogged_report_seconds = 0.05;
  absl::StatusOr<std::unique_ptr<GrpcServer>> s = GrpcServer::Start(o);
  ASSERT_TRUE(s.ok()) << s.status();
  FloodPastTheLogBurst(7);
  const std::string line = "[info] 7 more refused calls were not logged";
  for (int i = 0; i < 200 && log.text().find(line) == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_NE(log.text().find(line), std::string::npos) << log.text().substr(log.text().size() - 300);
  (*s)->Shutdown();
}

TEST(GrpcServerTest, AStoppingServerReportsTheCallsAFloodLeftUnlogged) {
  const testing::CapturedLog log;
  GrpcServerOptions o;
  o.listen = "127.0.0.1:0";
  o.unlogged_report_seconds = 3600;  // Only the report at the stop can tell of them.
  absl::StatusOr<std::unique_ptr<GrpcServer>> s = GrpcServer::Start(o);
  ASSERT_TRUE(s.ok()) << s.status();
  FloodPastTheLogBurst(9);
  EXPECT_EQ(log.text().find("more refused calls were not logged"), std::string::npos);
  (*s)->Shutdown();
  EXPECT_NE(log.text().find("[info] 9 more refused calls were not logged"), std::string::npos)
      << log.text().substr(log.text().size() - 300);
}

}  // namespace
}  // namespace radsearch::server
