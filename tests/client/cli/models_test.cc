// radsearch models: the binary against real servers on 127.0.0.1.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "tests/client/cli/cli_fixture.h"

namespace radsearch::client {
namespace {

TEST_F(RadsearchCliTest, ModelsListAndShow) {
  Result r = Cli("models list --json" + planner_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json models = nlohmann::json::parse(r.out);
  ASSERT_EQ(models.size(), 1u);
  EXPECT_TRUE(models[0]["default"].get<bool>());
  r = Cli("models show" + planner_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out).contains("metadata"));
  r = Cli("models list" + planner_addr_);
  EXPECT_NE(r.out.find(kDefaultModelName), std::string::npos);
}

// An empty list says so, in place of a table header with nothing under it.
TEST_F(RadsearchCliTest, AnEmptyModelListSaysSo) {
  testing::ScratchDir empty;
  planner::PlannerOptions po;
  po.listen = "127.0.0.1:0";
  po.store_dir = empty.str();
  std::unique_ptr<planner::PlannerServer> bare = *planner::PlannerServer::Create(po);
  Result r = Cli("models list --server 127.0.0.1:" + std::to_string(bare->port()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "the planner's model store holds no models\n");
  r = Cli("models list --json --server 127.0.0.1:" + std::to_string(bare->port()));
  EXPECT_EQ(nlohmann::json::parse(r.out), nlohmann::json::array());
}

}  // namespace
}  // namespace radsearch::client
