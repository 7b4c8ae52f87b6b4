// what the radsearch commands share: addresses, group options, error lines: the binary against real
// servers on 127.0.0.1.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/common/auth.h"
#include "tests/client/cli/cli_fixture.h"

namespace radsearch::client {
namespace {

TEST_F(RadsearchCliTest, GroupOptionsGoBeforeOrAfterTheAction) {
  for (const std::string& args :
       {"models" + planner_addr_ + " --json list", "models list --json" + planner_addr_,
        "models --json list" + planner_addr_}) {
    const Result r = Cli(args);
    ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out).size(), 1u) << args;
  }
  Result r = Cli("models" + planner_addr_ + " show");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out).contains("metadata"));
  for (const std::string& args :
       {"jobs" + trainer_addr_ + " --json list", "jobs list --json" + trainer_addr_}) {
    r = Cli(args);
    ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out), nlohmann::json::array()) << args;
  }
  r = Cli("jobs" + trainer_addr_ + " show job-000009");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("NOT_FOUND"), std::string::npos) << r.err;
  // The leaf's help says where its options are.
  r = Cli("jobs list --help");
  EXPECT_NE(r.out.find("--server"), std::string::npos) << r.out;
}

TEST_F(RadsearchCliTest, ACommandSentToTheOtherServerNamesTheServerItNeeds) {
  const std::string hint =
      "the server at the --server address does not serve this call (UNIMPLEMENTED: search, "
      "survey, policies, models and bench call the planner, finetune and jobs the trainer)";
  for (const std::string& args :
       {"finetune --layout trap2" + planner_addr_, "jobs list" + planner_addr_,
        "search --source 3,3" + trainer_addr_, "models list" + trainer_addr_,
        "survey" + trainer_addr_ + " </dev/null"}) {
    const Result r = Cli(args);
    EXPECT_EQ(r.code, 1) << args;
    EXPECT_EQ(r.err, "radsearch: " + hint + "\n") << args;
  }
}

// The addresses may come from the environment; --server wins over it.
TEST_F(RadsearchCliTest, AddressesComeFromTheEnvironmentAndServerWins) {
  const std::string bin = std::string(" ") + RADSEARCH_CLI_BIN;
  Result r =
      testing::RunCommand("env RADSEARCH_PLANNER=127.0.0.1:1" + bin + " health" + planner_addr_);
  EXPECT_EQ(r.code, 0) << r.err;
  r = testing::RunCommand("env RADSEARCH_PLANNER=127.0.0.1:" + std::to_string(planner_->port()) +
                          bin + " policies");
  EXPECT_EQ(r.code, 0) << r.err;
  r = testing::RunCommand("env RADSEARCH_TRAINER=127.0.0.1:" + std::to_string(trainer_->port()) +
                          bin + " jobs list --json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out), nlohmann::json::array());
}

TEST_F(RadsearchCliTest, ATokenFileIsSentWithEveryCall) {
  std::ofstream(dir_.str() + "/rover.token") << "secret-of-rover\n";
  std::ofstream(dir_.str() + "/auth.json")
      << R"({"identities": [{"name": "rover", "role": "detector", "token_sha256": ")" +
             server::Sha256Hex("secret-of-rover") + R"("}]})";
  planner::PlannerOptions po;
  po.listen = "127.0.0.1:0";
  po.store_dir = store_;
  po.auth_file = dir_.str() + "/auth.json";
  std::unique_ptr<planner::PlannerServer> guarded = *planner::PlannerServer::Create(po);
  const std::string server = " --server 127.0.0.1:" + std::to_string(guarded->port());
  const Result without = Cli("policies" + server);
  EXPECT_EQ(without.code, 1);
  EXPECT_NE(without.err.find("UNAUTHENTICATED"), std::string::npos) << without.err;
  const Result with = Cli("policies --token-file " + dir_.str() + "/rover.token" + server);
  EXPECT_EQ(with.code, 0) << with.err;
  EXPECT_NE(with.out.find("bayes"), std::string::npos);
  const Result by_env = testing::RunCommand(
      "RADSEARCH_TOKEN_FILE=" + dir_.str() + "/rover.token " + RADSEARCH_CLI_BIN +
      " search --layout empty --source 6.5,7.5 --seed 3" + server);
  EXPECT_EQ(by_env.code, 0) << by_env.err;
  const Result missing = Cli("policies --token-file " + dir_.str() + "/nope" + server);
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("--token-file"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace radsearch::client
