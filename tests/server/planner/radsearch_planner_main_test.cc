// The radsearch-planner binary's command line: --help, and one-line errors with exit code 2
// for bad flags (it never starts serving on them).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "tests/support/run_command.h"

namespace radsearch::planner {
namespace {

testing::CommandResult RunPlanner(const std::string& args) {
  return testing::RunCommand(std::string(RADSEARCH_PLANNER_BIN) + " " + args);
}

TEST(RadsearchPlannerMainTest, HelpDescribesTheServerAndItsChecks) {
  const testing::CommandResult r = RunPlanner("--help");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("radsearch-planner: the search-planning server"), std::string::npos);
  EXPECT_NE(r.out.find("--max-sessions"), std::string::npos);
  EXPECT_NE(r.out.find("POSITIVE"), std::string::npos) << r.out;
}

TEST(RadsearchPlannerMainTest, BadFlagsAreOneLineErrorsWithCodeTwo) {
  struct Case {
    const char* args;
    const char* says;
  };
  for (const Case& c : {Case{"--max-sessions -3", "--max-sessions: must be a number > 0, got '-3'"},
                        Case{"--poll-seconds 0", "--poll-seconds: must be a number > 0, got '0'"},
                        Case{"--session-idle-timeout soon", "must be a number > 0, got 'soon'"},
                        Case{"--stop-probability 2", "--stop-probability"},
                        Case{"--no-such-flag", "--no-such-flag"}}) {
    const testing::CommandResult r = RunPlanner(std::string("--listen 127.0.0.1:0 ") + c.args);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("radsearch-planner: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.find("1797693"), std::string::npos) << r.err;  // No limits of double.
  }
}

}  // namespace
}  // namespace radsearch::planner
