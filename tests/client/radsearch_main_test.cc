// The radsearch CLI binary as a whole: --help, usage errors, bad input, TLS; each command has
// its own test in tests/client/cli/.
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

TEST_F(RadsearchCliTest, HelpOnEveryCommand) {
  for (const char* cmd : {"", "search", "survey", "estimate", "policies", "models", "models list",
                          "models show", "health", "finetune", "jobs", "jobs watch", "bench"}) {
    const Result r = Cli(std::string(cmd) + " --help");
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.err;
    EXPECT_NE(r.out.find("--"), std::string::npos) << cmd;
  }
  const Result none = Cli("");
  EXPECT_TRUE(testing::IsUsageError(none, "radsearch")) << none.err;
  const Result bad = Cli("fly");
  EXPECT_TRUE(testing::IsUsageError(bad, "radsearch")) << bad.err;
  EXPECT_NE(
      bad.err.find("unknown command 'fly' (commands: search, survey, estimate, policies, models"),
      std::string::npos)
      << bad.err;
  const Result version = Cli("--version");
  EXPECT_TRUE(testing::IsVersionLine(version, "radsearch")) << version.out << version.err;
}

TEST_F(RadsearchCliTest, UnusableValuesAreUsageErrors) {
  const std::pair<const char*, const char*> cases[] = {
      {"search --source 3,3 --max-steps 0", "--max-steps"},
      {"search --source 3,3 --intensity -5", "--intensity"},
      {"search --source 3,3 --background 0", "--background"},
      {"search --source 3,3 --model-version -1", "--model-version"},
      {"search --source 3,3 --delay -1", "--delay"},
      {"search --source 3,3 --seed -1", "--seed"},
      {"bench --seconds 1 --seed -1", "--seed"},
      {"finetune --layout trap2 --seed -1", "--seed"},
      {"models show --version -2", "--version"},
      {"bench --intensity -5 --seconds 1", "--intensity"},
      // Checked here, before any trainer is asked (the --server given is the planner's).
      {"finetune --layout trap2 --episodes -3", "--episodes"},
      {"finetune --layout trap2 --base-version -1", "--base-version"}};
  for (const auto& [args, option] : cases) {
    const Result r = Cli(std::string(args) + planner_addr_);
    EXPECT_TRUE(testing::IsUsageError(r, "radsearch")) << args << ": " << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << args << ": " << r.err;
  }
}

TEST_F(RadsearchCliTest, BadInputIsAOneLineError) {
  Result r = Cli("search --layout no-such-layout --source 1,1" + planner_addr_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("radsearch:"), std::string::npos);
  r = Cli("search --layout one-wall --source 5,0 --intensity 1000" + planner_addr_);
  EXPECT_EQ(r.code, 1) << r.out;
  r = Cli("search --layout one-wall --source 8,2 --policy teleport" + planner_addr_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("NOT_FOUND"), std::string::npos) << r.err;
  r = Cli("search --layout one-wall --source 8,2 --policy bayes --intensity-range 2000,1000" +
          planner_addr_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("intensity range"), std::string::npos) << r.err;
  r = Cli("search --layout one-wall --source 8,2 --policy gradient --background-uncertainty 0.2" +
          planner_addr_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("takes the background as known"), std::string::npos) << r.err;
  // Nothing listens there: the error says what to check.
  r = Cli("health --server 127.0.0.1:1");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("(UNAVAILABLE: is a server running at the --server address, and does it "
                       "serve TLS exactly when --tls or --tls-ca is given?)"),
            std::string::npos)
      << r.err;
  r = Cli("health --tls-ca " + dir_.str() + "/missing.pem" + planner_addr_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--tls-ca: cannot read"), std::string::npos) << r.err;
  r = Cli("health --tls-cert " + Tls("client.pem") + planner_addr_);
  EXPECT_TRUE(testing::IsUsageError(r, "radsearch")) << r.err;
  EXPECT_NE(r.err.find("--tls-cert requires --tls-key"), std::string::npos) << r.err;
}

TEST_F(RadsearchCliTest, CallsServersOverTls) {
  const std::unique_ptr<planner::PlannerServer> planner =
      StartPlanner({Tls("server.pem"), Tls("server.key"), Tls("ca.pem")});  // Mutual TLS.
  const std::unique_ptr<trainer::TrainerServer> trainer =
      StartTrainer({Tls("server.pem"), Tls("server.key"), ""});
  const std::string at_planner = " --server 127.0.0.1:" + std::to_string(planner->port());
  const std::string ca = " --tls-ca " + Tls("ca.pem");
  const std::string certificate =
      " --tls-cert " + Tls("client.pem") + " --tls-key " + Tls("client.key");

  Result r =
      Cli("search --layout one-wall --source 8.2,2.3 --json" + at_planner + ca + certificate);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["found"].get<bool>());
  // The options may come before the command too, and from the environment, as the address.
  r = Cli(ca + certificate + " health" + at_planner);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("SERVING"), std::string::npos);
  r = testing::RunCommand(
      "env RADSEARCH_PLANNER=127.0.0.1:" + std::to_string(planner->port()) +
      " RADSEARCH_TLS_CA=" + Tls("ca.pem") + " RADSEARCH_TLS_CERT=" + Tls("client.pem") +
      " RADSEARCH_TLS_KEY=" + Tls("client.key") + " " + RADSEARCH_CLI_BIN + " health");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("SERVING"), std::string::npos);
  // Without the client certificate, or without TLS, the planner refuses the call.
  for (const std::string& flags : {ca, std::string()}) {
    r = Cli("health" + at_planner + flags);
    EXPECT_EQ(r.code, 1) << flags;
    EXPECT_NE(r.err.find("UNAVAILABLE"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // The trainer over TLS; the command it suggests carries the TLS options.
  const std::string at_trainer = " --server 127.0.0.1:" + std::to_string(trainer->port());
  r = Cli("finetune --layout trap2 --episodes 20" + at_trainer + ca);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("follow it with: radsearch jobs watch job-"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(at_trainer + ca + "\n"), std::string::npos) << r.out;
  r = Cli("jobs list --json" + at_trainer + ca);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).size(), 1u);
}

}  // namespace
}  // namespace radsearch::client
