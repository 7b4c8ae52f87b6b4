#include "server/planner/planner_server.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <thread>

#include "client/planner_client.h"
#include "tests/support/captured_log.h"
#include "tests/support/http_get.h"
#include "tests/support/loopback.h"
#include "tests/support/redis_server.h"
#include "tests/support/run_command.h"
#include "tests/support/test_store.h"

namespace radsearch::planner {
namespace {

TEST(PlannerServerTest, NotServingUntilAModelIsLoaded) {
  spdlog::set_level(spdlog::level::warn);
  testing::ScratchDir dir;
  PlannerOptions o;
  o.listen = "127.0.0.1:0";
  o.store_dir = dir.str();
  o.poll_seconds = 0.05;
  absl::StatusOr<std::unique_ptr<PlannerServer>> s = PlannerServer::Create(o);
  ASSERT_TRUE(s.ok()) << s.status();
  client::PlannerClient c(client::MakeChannel("127.0.0.1:" + std::to_string((*s)->port())));
  EXPECT_EQ(*c.Health(), "NOT_SERVING");
  EXPECT_EQ(*c.Health("radsearch.v1.SearchPlanner"), "NOT_SERVING");
  // A dqn session has no model to pin; model-free policies still work.
  v1::StartSearchRequest r;
  r.mutable_area()->set_width(10);
  r.mutable_area()->set_height(10);
  const absl::Status none = c.StartSearch(r).status();
  EXPECT_TRUE(absl::IsNotFound(none)) << none;
  // It says which policies would serve the search without one.
  EXPECT_NE(none.message().find("policy 'dqn' runs a trained model; bayes, gradient, uniform1"),
            std::string::npos)
      << none;
  r.set_policy("gradient");
  EXPECT_TRUE(c.StartSearch(r).ok());

  ASSERT_TRUE(ModelStore(dir.str()).Publish(kDefaultModelName, *LoadDefaultModel(), {}).ok());
  std::string health;
  for (int i = 0; i < 250 && health != "SERVING"; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    health = *c.Health();
  }
  EXPECT_EQ(health, "SERVING");
  EXPECT_EQ(*c.Health("radsearch.v1.ModelRegistry"), "SERVING");
  (*s)->Shutdown();
  EXPECT_FALSE(c.Health().ok());
}

TEST(PlannerServerTest, AStartWithAnEmptyStoreWarnsThatDqnCannotServe) {
  const testing::CapturedLog log;
  testing::ScratchDir dir;
  PlannerOptions o;
  o.listen = "127.0.0.1:0";
  o.store_dir = dir.str();
  absl::StatusOr<std::unique_ptr<PlannerServer>> s = PlannerServer::Create(o);
  ASSERT_TRUE(s.ok()) << s.status();
  (*s)->Shutdown();
  EXPECT_NE(log.text().find("[warning] the model store holds no model yet: policy dqn "
                            "answers NOT_FOUND until a version is published there; bayes, "
                            "gradient, uniform1"),
            std::string::npos)
      << log.text();
}

TEST(PlannerServerTest, AMissingStoreIsAStartError) {
  PlannerOptions o;
  o.listen = "127.0.0.1:0";
  o.store_dir = "/nonexistent/radsearch-store";
  EXPECT_TRUE(absl::IsNotFound(PlannerServer::Create(o).status()));
}

TEST(PlannerServerTest, ServesMetricsOfItsCallsSessionsModelsAndRedis) {
  testing::RedisServer redis;
  ASSERT_TRUE(redis.ready());
  PlannerOptions o;
  o.metrics_listen = "127.0.0.1:0";
  o.redis.address = redis.address();
  std::unique_ptr<PlannerServer> s = testing::StartPlanner(o);
  ASSERT_NE(s, nullptr);
  ASSERT_GT(s->metrics_port(), 0);
  client::PlannerClient c(client::MakeChannel(testing::Loopback(s->port())));
  v1::StartSearchRequest r;
  r.mutable_area()->set_width(10);
  r.mutable_area()->set_height(10);
  ASSERT_TRUE(c.StartSearch(r).ok());
  r.set_policy("bayes");
  ASSERT_TRUE(c.StartSearch(r).ok());
  EXPECT_TRUE(absl::IsNotFound(c.Observe("nope", {{0, 0}, 25.0, 1.0}).status()));
  const std::string text = testing::HttpGet(s->metrics_port(), "/metrics");
  for (const std::string expected :
       {"radsearch_planner_live_sessions{policy=\"dqn\"} 1",
        "radsearch_planner_live_sessions{policy=\"bayes\"} 1",
        "radsearch_planner_live_sessions{policy=\"gradient\"} 0",
        "radsearch_grpc_calls_total{code=\"OK\",method=\"radsearch.v1.SearchPlanner/"
        "StartSearch\"} 2",
        "radsearch_grpc_calls_total{code=\"NOT_FOUND\",method=\"radsearch.v1.SearchPlanner/"
        "Observe\"} 1",
        "radsearch_grpc_call_seconds_count{method=\"radsearch.v1.SearchPlanner/Observe\"} 1",
        "radsearch_planner_sessions_rebuilt_total 0",
        "radsearch_planner_model_versions{model=\"dqn-10x10\"} 2",
        "radsearch_redis_errors_total 0"}) {
    EXPECT_NE(text.find(expected), std::string::npos) << expected << " in:\n" << text;
  }
  EXPECT_NE(text.find("radsearch_redis_commands_total"), std::string::npos);
  testing::ScratchDir dir;
  std::ofstream(dir.str() + "/m.txt") << text;
  const testing::CommandResult lint =
      testing::RunCommand("promtool check metrics < " + dir.str() + "/m.txt");
  EXPECT_EQ(lint.code, 0) << lint.out << lint.err;
}

}  // namespace
}  // namespace radsearch::planner
