// radsearch survey: the binary against real servers on 127.0.0.1.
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

TEST_F(RadsearchCliTest, ASurveyTakesItsMeasurementsFromTheInput) {
  Result r = Cli("survey --layout one-wall --policy bayes" + planner_addr_ +
                 Input("walk", "25\n# moved\n27 1\n\n30\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("move 0 at (0, 0): 25 counts -> go "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("move 2 at ("), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("move 3 at ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("survey ended after 2 moves with policy bayes: the input ended."),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("final estimate: none"), std::string::npos) << r.out;

  // The planner ends it at the step limit, whatever lines are left.
  // A background known roughly goes to the planner, and into the log's header.
  const std::string log = dir_.str() + "/uncertain.log";
  r =
      Cli("survey --layout one-wall --policy bayes --background 18 --background-uncertainty 0.2 "
          "--log " +
          log + planner_addr_ + Input("rough", "25\n27\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("background learned from the counts: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" cps (told 18.0 cps)"), std::string::npos) << r.out;
  std::ifstream written(log);
  std::string header;
  std::getline(written, header);
  EXPECT_TRUE(absl::EndsWith(header,
                             ", background 18 cps, max steps 100, intensity range "
                             "default, background uncertainty 0.2"))
      << header;

  r = Cli("survey --layout empty --policy bayes --max-steps 2 --json" + planner_addr_ +
          Input("five", "25\n25\n25\n25\n25\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["steps"], 2);
  EXPECT_EQ(j["path"].size(), 3u);
  EXPECT_EQ(j["path"][0]["x"], 0);
  EXPECT_EQ(j["path"][0]["counts"], 25.0);
  EXPECT_TRUE(j["search_ended"].get<bool>());
  EXPECT_FALSE(j["source_reached"].get<bool>());
  EXPECT_TRUE(j["estimate"].is_null());
  EXPECT_EQ(j["policy"], "bayes");

  // A line that is no measurement, and one the planner refuses, end it with one line saying why.
  r = Cli("survey" + planner_addr_ + Input("bad", "25\nabc\n"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("line 2: COUNTS must be a number >= 0, got 'abc'"), std::string::npos)
      << r.err;
  r = Cli("survey --policy bayes" + planner_addr_ + Input("jump", "25\n5,5 25\n"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("INVALID_ARGUMENT"), std::string::npos) << r.err;
  r = Cli("survey --layout one-wall --start 5,0" + planner_addr_ + Input("wall", "25\n"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--start 5,0 is a wall node"), std::string::npos) << r.err;
  r = Cli("survey" + planner_addr_ + " </dev/null");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("the input ended before the first line"), std::string::npos) << r.err;
}

TEST_F(RadsearchCliTest, ASurveyGoesOnThroughAPlannerRestart) {
  const std::string fifo = dir_.str() + "/detector";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string err = dir_.str() + "/survey.err";
  FILE* out = popen((std::string(RADSEARCH_CLI_BIN) + " survey --layout empty --policy bayes" +
                     planner_addr_ + " < " + fifo + " 2>" + err)
                        .c_str(),
                    "r");
  ASSERT_NE(out, nullptr);
  std::ofstream detector(fifo);  // Opens once the survey does.
  detector << "25" << std::endl;
  char line[512];
  ASSERT_NE(fgets(line, sizeof(line), out), nullptr);
  EXPECT_EQ(std::string(line).rfind("move 0 at (0, 0): 25 counts -> go ", 0), 0u) << line;
  const int port = planner_->port();
  planner_.reset();
  planner_ = StartPlanner({}, port);
  detector << "26\n27" << std::endl;
  detector.close();
  const std::string rest = testing::ReadAll(out);
  const int status = pclose(out);
  std::ifstream err_file(err);
  const std::string errors((std::istreambuf_iterator<char>(err_file)), {});
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << errors;
  EXPECT_NE(rest.find("move 1 at ("), std::string::npos) << rest;
  EXPECT_NE(rest.find("move 2 at ("), std::string::npos) << rest;
  EXPECT_NE(rest.find("survey ended after 2 moves with policy bayes: the input ended."),
            std::string::npos)
      << rest;
  EXPECT_NE(rest.find("the planner lost the session 1 time(s)"), std::string::npos) << rest;
}

TEST_F(RadsearchCliTest, ASurveyStartedAgainWithItsLogGoesOnWhereItStopped) {
  const std::string survey = "survey --layout one-wall --policy bayes --json" + planner_addr_;
  const Result whole = Cli(survey + Input("whole", "25\n26\n30\n"));
  ASSERT_EQ(whole.code, 0) << whole.err;
  const std::string log = " --log " + dir_.str() + "/walk.log";
  Result r = Cli(survey + log + Input("first", "25\n26\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["steps"], 1);
  r = Cli(survey + log + Input("rest", "30\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("replaying the 2 measurements of"), std::string::npos) << r.err;
  const nlohmann::json resumed = nlohmann::json::parse(r.out);
  EXPECT_EQ(resumed["steps"], 2);
  EXPECT_EQ(resumed["path"], nlohmann::json::parse(whole.out)["path"]);
  EXPECT_EQ(resumed["estimate"], nlohmann::json::parse(whole.out)["estimate"]);
  // Another survey's settings are refused, and the log is left as it was.
  r = Cli(survey + " --seed 2" + log + Input("other", "30\n"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("is the log of another survey"), std::string::npos) << r.err;
  std::ifstream in(dir_.str() + "/walk.log");
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  EXPECT_EQ(lines, 4);  // The header and three measurements.
}

TEST_F(RadsearchCliTest, ASurveyStartedAgainWithItsLogKeepsItsModelVersion) {
  const std::string survey = "survey --layout one-wall --json" + planner_addr_;
  const std::string log = " --log " + dir_.str() + "/walk.log";
  Result r = Cli(survey + log + Input("first", "25\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["model_version"], 1);
  ASSERT_TRUE(ModelStore(store_).Publish(kDefaultModelName, *LoadDefaultModel(), {}).ok());
  int newest = 1;  // What a survey without a log gets, once the planner has loaded version 2.
  for (int i = 0; i < 200 && newest == 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    r = Cli(survey + Input("fresh", "25\n"));
    ASSERT_EQ(r.code, 0) << r.err;
    newest = nlohmann::json::parse(r.out)["model_version"];
  }
  ASSERT_EQ(newest, 2);
  r = Cli(survey + log + Input("rest", "26\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json resumed = nlohmann::json::parse(r.out);
  EXPECT_EQ(resumed["model_version"], 1);
  EXPECT_EQ(resumed["steps"], 1);
  EXPECT_NE(r.err.find(absl::StrCat("walk.log pins model ", kDefaultModelName,
                                    " version 1, the one the survey began on")),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace radsearch::client
