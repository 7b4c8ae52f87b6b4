// radsearch jobs: the binary against real servers on 127.0.0.1.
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

// An empty list says so, in place of a table header with nothing under it.
TEST_F(RadsearchCliTest, AnEmptyJobListSaysSo) {
  const Result r = Cli("jobs list" + trainer_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "the trainer has no jobs\n");
}

TEST_F(RadsearchCliTest, JobsListShowWatchAndCancel) {
  Result r = Cli("finetune --layout one-wall --episodes 20 --json" + trainer_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string id = nlohmann::json::parse(r.out)["job_id"].get<std::string>();
  r = Cli("jobs watch " + id + " --json" + trainer_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["state"], "succeeded");
  r = Cli("jobs list --json" + trainer_addr_);
  EXPECT_EQ(nlohmann::json::parse(r.out).size(), 1u);
  r = Cli("jobs show " + id + trainer_addr_);
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(nlohmann::json::parse(r.out)["job_id"], id);
  r = Cli("jobs cancel " + id + trainer_addr_);
  EXPECT_EQ(r.code, 1);  // Already ended.
  EXPECT_NE(r.err.find("FAILED_PRECONDITION"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace radsearch::client
