// The radsearch-planner binary's command line: --help, and one-line errors with exit code 2
// for bad flags (it never starts serving on them).
#include <gtest/gtest.h>

#include <string>

#include "tests/support/run_command.h"

namespace radsearch::planner {
namespace {

TEST(RadsearchPlannerMainTest, HelpDescribesTheServerAndItsChecks) {
  const testing::CommandResult r = testing::RunCommand(RADSEARCH_PLANNER_BIN " --help");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("radsearch-planner: the search-planning server"), std::string::npos);
  EXPECT_NE(r.out.find("--max-sessions"), std::string::npos);
  EXPECT_NE(r.out.find("POSITIVE"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--tls-cert"), std::string::npos) << r.out;
  const testing::CommandResult v = testing::RunCommand(RADSEARCH_PLANNER_BIN " --version");
  EXPECT_TRUE(testing::IsVersionLine(v, "radsearch-planner")) << v.out << v.err;
}

TEST(RadsearchPlannerMainTest, TlsFilesThatCannotBeReadStopTheStart) {
  const testing::CommandResult r =
      testing::RunCommand("timeout 10 " RADSEARCH_PLANNER_BIN
                          " --listen 127.0.0.1:0 --tls-cert /nonexistent.pem --tls-key /x.key");
  EXPECT_EQ(r.code, 1) << r.err;
  // The server's log (spdlog, on standard output) says why.
  EXPECT_NE(r.out.find("cannot start the planner: NOT_FOUND: --tls-cert: cannot read "
                       "/nonexistent.pem"),
            std::string::npos)
      << r.out;
}

TEST(RadsearchPlannerMainTest, BadFlagsAreOneLineErrorsWithCodeTwo) {
  struct Case {
    const char* args;
    const char* says;
  };
  // Should a case parse after all, the planner serves on loopback and is stopped after 10 s
  // (exit code 124, not a usage error).
  for (const Case& c : {Case{"--max-sessions -3", "--max-sessions: must be a number > 0, got '-3'"},
                        Case{"--poll-seconds 0", "--poll-seconds: must be a number > 0, got '0'"},
                        Case{"--session-idle-timeout soon", "must be a number > 0, got 'soon'"},
                        Case{"--stop-probability 2", "--stop-probability"},
                        Case{"--tls-cert server.pem", "--tls-cert requires --tls-key"},
                        Case{"--tls-client-ca ca.pem", "--tls-client-ca requires --tls-cert"},
                        Case{"--no-such-flag", "--no-such-flag"}}) {
    const testing::CommandResult r = testing::RunCommand(
        std::string("timeout 10 " RADSEARCH_PLANNER_BIN " --listen 127.0.0.1:0 ") + c.args);
    EXPECT_TRUE(testing::IsUsageError(r, "radsearch-planner")) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("1797693"), std::string::npos) << r.err;  // No limits of double.
  }
}

}  // namespace
}  // namespace radsearch::planner
