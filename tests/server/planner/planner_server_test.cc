#include "server/planner/planner_server.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <thread>

#include "client/planner_client.h"
#include "tests/support/captured_log.h"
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

}  // namespace
}  // namespace radsearch::planner
