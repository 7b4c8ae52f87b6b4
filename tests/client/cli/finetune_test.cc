// radsearch finetune: the binary against real servers on 127.0.0.1.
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

TEST_F(RadsearchCliTest, FinetuneWaitThenThePlannerServesTheLayout) {
  Result r = Cli("finetune --layout one-wall --episodes 20 --wait --json" + trainer_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json job = nlohmann::json::parse(r.out);
  EXPECT_EQ(job["state"], "succeeded");
  EXPECT_EQ(job["result_version"], 2);
  // The planner picks the version up and serves it for one-wall only.
  for (int i = 0; i < 100 && planner_->registry().List().size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r = Cli("search --layout one-wall --source 8,2 --intensity 2000 --json" + planner_addr_);
  EXPECT_EQ(nlohmann::json::parse(r.out)["model_version"], 2);
  r = Cli("search --layout empty --source 8,2 --intensity 2000 --json" + planner_addr_);
  EXPECT_EQ(nlohmann::json::parse(r.out)["model_version"], 1);
}

TEST_F(RadsearchCliTest, FinetuneWithoutWaitSaysHowToFollowTheJob) {
  const Result r = Cli("finetune --layout one-wall --episodes 20" + trainer_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("queued (20 episodes); follow it with: radsearch jobs watch"),
            std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace radsearch::client
