// radsearch estimate: the binary against real servers on 127.0.0.1.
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

TEST_F(RadsearchCliTest, AnEstimateFromASurveysLogIsTheSurveysFinalEstimate) {
  const std::string log = dir_.str() + "/walk.log";
  const Result survey =
      Cli("survey --layout one-wall --policy bayes --background 30 --json --log " + log +
          planner_addr_ + Input("walk", "30\n40\n60\n90\n150\n"));
  ASSERT_EQ(survey.code, 0) << survey.err;
  const nlohmann::json surveyed = nlohmann::json::parse(survey.out);
  ASSERT_FALSE(surveyed["estimate"].is_null()) << survey.out;
  Result r = Cli("estimate --layout one-wall --json " + log);
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["measurements"], surveyed["path"].size());
  EXPECT_EQ(j["background_cps"], 30.0);  // The log's.
  EXPECT_TRUE(j["intensity_range"].is_null());
  for (const char* field : {"x", "y", "intensity", "sigma_x", "sigma_y", "sigma_intensity"}) {
    const double want = surveyed["estimate"][field];
    EXPECT_NEAR(j["estimate"][field].get<double>(), want, 1e-6 * std::abs(want)) << field;
  }
  // The settings given here stand over the log's.
  r = Cli("estimate --layout one-wall --background 25 --intensity-range 450,550 --json " + log);
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["background_cps"], 25.0);
  EXPECT_EQ(j["intensity_range"], nlohmann::json::array({450.0, 550.0}));
  const double intensity = j["estimate"]["intensity"];
  EXPECT_GE(intensity, 450.0);
  EXPECT_LE(intensity, 550.0);
  // A last line cut short by a crash is dropped, and said to be.
  std::ofstream(log, std::ios::app) << "1,1 9";
  r = Cli("estimate --layout one-wall " + log);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(
      r.out.find(absl::StrCat(surveyed["path"].size(), " measurements of ", log,
                              ", background 30 cps, intensity range default\nfinal estimate: (")),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.err.find("dropped its last line, which a crash cut short"), std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("S start  D detector  o visited"), std::string::npos) << r.out;  // The map.
  // A survey told its background roughly learned it; its log's estimate learns it alike, with
  // the posterior the survey's policy learned it with (dqn: its source plane's).
  const auto rough_log = [this](const std::string& policy) {
    return dir_.str() + "/rough-" + policy + ".log";
  };
  for (const std::string policy : {"bayes", "dqn"}) {
    const Result learned =
        Cli("survey --layout one-wall --policy " + policy +
            " --background 18 --background-uncertainty 0.2 --json --log " + rough_log(policy) +
            planner_addr_ + Input("rough", "25\n30\n45\n70\n120\n200\n"));
    ASSERT_EQ(learned.code, 0) << learned.err;
    const nlohmann::json rough_survey = nlohmann::json::parse(learned.out);
    ASSERT_FALSE(rough_survey["estimate"].is_null()) << learned.out;
    r = Cli("estimate --layout one-wall --json " + rough_log(policy));
    ASSERT_EQ(r.code, 0) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["told_background_cps"], 18.0);
    EXPECT_EQ(j["background_uncertainty"], 0.2);
    EXPECT_NEAR(j["background_cps"].get<double>(), rough_survey["background_cps"].get<double>(),
                1e-9)
        << policy;
    EXPECT_NE(j["background_cps"].get<double>(), 18.0);  // Learned, not taken as told.
    for (const char* field : {"x", "y", "intensity", "sigma_x", "sigma_y", "sigma_intensity"}) {
      const double want = rough_survey["estimate"][field];
      EXPECT_NEAR(j["estimate"][field].get<double>(), want, 1e-6 * std::abs(want))
          << policy << " " << field;
    }
  }
  const std::string rough = rough_log("bayes");
  // Told it as known here, the estimate takes it as known.
  r = Cli("estimate --layout one-wall --background-uncertainty 0 --json " + rough);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["background_cps"], 18.0);
  // Lines from elsewhere, on standard input: background only.
  r = Cli("estimate --json" + Input("quiet", "0,0 25\n1,0 24\n1,1 26 1\n"));
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["measurements"], 3);
  EXPECT_TRUE(j["estimate"].is_null());
}

TEST_F(RadsearchCliTest, AnEstimateRefusesWhatIsNoWalkOnItsArea) {
  const std::string log = dir_.str() + "/walk.log";
  ASSERT_EQ(Cli("survey --layout one-wall --log " + log + planner_addr_ + Input("w", "25\n")).code,
            0);
  const std::pair<std::string, std::string> cases[] = {
      {"estimate " + log, "is the log of a survey of area"},  // The default layout is empty.
      {"estimate" + Input("unplaced", "0,0 25\n27\n"),
       "standard input line 2: '27' does not say where it was taken"},
      {"estimate" + Input("jump", "0,0 25\n5,5 25\n"),
       "standard input line 2: position (5, 5) is not reachable in one move from (0, 0)"},
      {"estimate --layout one-wall" + Input("wall", "5,0 25\n"),
       "line 1: position (5, 0) is a wall"},
      {"estimate" + Input("none", "# nothing\n"), "standard input holds no measurements"},
      {"estimate " + dir_.str() + "/missing.log", "cannot read"},
      {"estimate --intensity-range 500,100" + Input("one", "0,0 25\n"),
       "the intensity range needs MIN < MAX"}};
  for (const auto& [args, error] : cases) {
    const Result r = Cli(args);
    EXPECT_EQ(r.code, 1) << args;
    EXPECT_NE(r.err.find(error), std::string::npos) << args << ": " << r.err;
  }
}

}  // namespace
}  // namespace radsearch::client
