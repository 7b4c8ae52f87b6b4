// radsearch search: the binary against real servers on 127.0.0.1.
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

TEST_F(RadsearchCliTest, SearchJsonMatchesTheLabContract) {
  const Result r =
      Cli("search --layout one-wall --source 8.2,2.3 --intensity 1000 --json" + planner_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"policy", "found", "steps", "path", "estimate"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["found"].get<bool>());
  EXPECT_TRUE(j["source_reached"].get<bool>());
  EXPECT_EQ(j["model"], kDefaultModelName);
  EXPECT_EQ(j["path"].size(), j["steps"].get<size_t>() + 1);
  EXPECT_NEAR(j["estimate"]["x"].get<double>(), 8.2, 0.3);
}

TEST_F(RadsearchCliTest, SearchDrawsTheMapWithoutATerminal) {
  const Result r =
      Cli("search --layout empty --source 6,6 --intensity 2000 --policy bayes" + planner_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("found the source's node"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("final estimate"), std::string::npos) << r.out;
  // Told what the source's intensity is.
  const Result told =
      Cli("search --layout empty --source 6,6 --intensity 2000 --policy bayes "
          "--intensity-range 1500,2500" +
          planner_addr_);
  ASSERT_EQ(told.code, 0) << told.err;
  EXPECT_NE(told.out.find("found the source's node"), std::string::npos) << told.out;
}

TEST_F(RadsearchCliTest, ASearchThatPassesTheSourceSaysWhereItStopped) {
  // No source signal: the scan's first move (right) walks over the source's node, the planner
  // never declares the source, and the search ends at the step limit.
  const Result r =
      Cli("search --layout empty --source 1,0.2 --intensity 0 --policy uniform2 "
          "--max-steps 30" +
          planner_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(
      r.out.find("did NOT reach the source (it passed over the source's node) after 30 moves"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("ended without declaring the source"), std::string::npos) << r.out;
}

TEST_F(RadsearchCliTest, ASearchGoesOnThroughAPlannerRestart) {
  // The search takes a move every 0.15 s; the planner restarts 0.5 s in, losing its session.
  std::thread restart = RestartPlannerIn(0.5);
  const Result r = Cli("search --layout one-wall --source 8.2,2.3 --delay 0.15" + planner_addr_);
  restart.join();
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("found the source's node"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the planner lost the session 1 time(s)"), std::string::npos) << r.out;
  // Told not to resume, the search ends with the error of the call the restart broke:
  // CANCELLED in flight, UNAVAILABLE while the planner is down, NOT_FOUND after.
  std::thread again = RestartPlannerIn(0.5);
  const Result off = Cli(
      "search --layout one-wall --source 8.2,2.3 --delay 0.15 --resume-seconds 0" + planner_addr_);
  again.join();
  EXPECT_EQ(off.code, 1);
  EXPECT_EQ(off.out.find("found the source's node"), std::string::npos) << off.out;
  EXPECT_TRUE(off.err.find("CANCELLED") != std::string::npos ||
              off.err.find("UNAVAILABLE") != std::string::npos ||
              off.err.find("NOT_FOUND") != std::string::npos)
      << off.err;
}

TEST_F(RadsearchCliTest, LayoutHelpNamesTheShippedLayouts) {
  for (const char* cmd : {"search", "finetune", "bench"}) {
    const Result r = Cli(std::string(cmd) + " --help");
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.err;
    for (const char* name : {"empty", "one-wall", "trap1-4m", "trap2"}) {
      EXPECT_NE(r.out.find(name), std::string::npos) << cmd << " --help lacks " << name;
    }
  }
}

}  // namespace
}  // namespace radsearch::client
