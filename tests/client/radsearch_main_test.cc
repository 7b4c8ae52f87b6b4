// The radsearch CLI binary against real planner and trainer servers on 127.0.0.1.
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/planner/planner_server.h"
#include "server/trainer/trainer_server.h"
#include "tests/support/run_command.h"
#include "tests/support/test_store.h"

namespace radsearch::client {
namespace {

using Result = testing::CommandResult;

// A file of the test certificates in tests/data/tls.
std::string Tls(const std::string& file) { return std::string(RADSEARCH_TLS_DIR) + "/" + file; }

Result RunCli(const std::string& args) {
  return testing::RunCommand(std::string(RADSEARCH_CLI_BIN) + " " + args);
}

class RadsearchCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);
    store_ = testing::ShippedStoreCopy(dir_.str() + "/store");
    planner_ = StartPlanner({});
    trainer_ = StartTrainer({});
    planner_addr_ = " --server 127.0.0.1:" + std::to_string(planner_->port());
    trainer_addr_ = " --server 127.0.0.1:" + std::to_string(trainer_->port());
  }
  // A planner and a trainer on 127.0.0.1 (port 0 unless given) and the fixture's store.
  std::unique_ptr<planner::PlannerServer> StartPlanner(const server::ServerTls& tls, int port = 0) {
    planner::PlannerOptions po;
    po.listen = "127.0.0.1:" + std::to_string(port);
    po.store_dir = store_;
    po.poll_seconds = 0.05;
    po.tls = tls;
    return *planner::PlannerServer::Create(po);
  }
  std::unique_ptr<trainer::TrainerServer> StartTrainer(const server::ServerTls& tls) {
    trainer::TrainerOptions to;
    to.listen = "127.0.0.1:0";
    to.jobs.store_dir = store_;
    to.jobs.recipe = testing::TinyRecipe();
    to.jobs.threads = 1;
    to.jobs.eval_searches = 3;
    to.tls = tls;
    return *trainer::TrainerServer::Create(to);
  }
  // Restarts the fixture's planner on its port `seconds` from now, losing its sessions.
  std::thread RestartPlannerIn(double seconds) {
    return std::thread([this, seconds, port = planner_->port()] {
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
      planner_.reset();
      planner_ = StartPlanner({}, port);
    });
  }
  Result Cli(const std::string& args) { return RunCli(args); }
  // " < FILE": a file of the scratch folder holding `text`, as a command's standard input.
  std::string Input(const std::string& name, const std::string& text) {
    const std::string path = dir_.str() + "/" + name;
    std::ofstream(path) << text;
    return " < " + path;
  }
  testing::ScratchDir dir_;
  std::string store_;
  std::unique_ptr<planner::PlannerServer> planner_;
  std::unique_ptr<trainer::TrainerServer> trainer_;
  std::string planner_addr_, trainer_addr_;
};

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

// Values no command can use are usage errors before any call, naming the option.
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

TEST_F(RadsearchCliTest, LayoutHelpNamesTheShippedLayouts) {
  for (const char* cmd : {"search", "finetune", "bench"}) {
    const Result r = Cli(std::string(cmd) + " --help");
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.err;
    for (const char* name : {"empty", "one-wall", "trap1-4m", "trap2"}) {
      EXPECT_NE(r.out.find(name), std::string::npos) << cmd << " --help lacks " << name;
    }
  }
}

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

// The planner ends a search, not the simulated detector: one that walks over the source's node
// and on says so, and where it stopped.
TEST_F(RadsearchCliTest, ASearchThatPassesTheSourceSaysWhereItStopped) {
  // No source signal: the first move (right) walks over the source's node, the planner never
  // declares the source, and the search ends at the step limit.
  const Result r =
      Cli("search --layout empty --source 1,0.2 --intensity 0 --policy bayes "
          "--max-steps 30" +
          planner_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(
      r.out.find("did NOT reach the source (it passed over the source's node) after 30 moves"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("ended without declaring the source"), std::string::npos) << r.out;
}

// A survey reads a real detector's counts from its input, one line each, and says after each
// where to go next.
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

// The planner restarts while the survey waits for its second line: the survey goes on in a new
// session that replays the first.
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

// A survey with a log whose client died goes on where it stopped when started again.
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

// Once a survey is over, its log gives the same final estimate without a planner.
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

// A survey started again with its log runs on the model version it began on, though a newer one
// has been published since.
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

TEST_F(RadsearchCliTest, ModelsPoliciesHealth) {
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
  r = Cli("policies --json" + planner_addr_);
  ASSERT_EQ(r.code, 0);
  const nlohmann::json policies = nlohmann::json::parse(r.out);
  EXPECT_GE(policies.size(), 6u);
  for (const nlohmann::json& p : policies) {
    EXPECT_EQ(p["takes_intensity_range"].get<bool>(), p["name"] == "bayes") << p;
    EXPECT_EQ(p["learns_background"].get<bool>(), p["name"] == "bayes" || p["name"] == "dqn") << p;
  }
  r = Cli("health" + planner_addr_);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("SERVING"), std::string::npos);
  // The addresses may come from the environment; --server wins over it.
  const std::string bin = std::string(" ") + RADSEARCH_CLI_BIN;
  r = testing::RunCommand("env RADSEARCH_PLANNER=127.0.0.1:1" + bin + " health" + planner_addr_);
  EXPECT_EQ(r.code, 0) << r.err;
  r = testing::RunCommand("env RADSEARCH_PLANNER=127.0.0.1:" + std::to_string(planner_->port()) +
                          bin + " policies");
  EXPECT_EQ(r.code, 0) << r.err;
  r = testing::RunCommand("env RADSEARCH_TRAINER=127.0.0.1:" + std::to_string(trainer_->port()) +
                          bin + " jobs list --json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out), nlohmann::json::array());
}

// A planner command sent to the trainer, or a trainer command to the planner, says which
// server each command calls instead of printing gRPC's empty UNIMPLEMENTED message.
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

// `models` and `jobs` take --server and --json before their action as well as after it.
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

// An empty list says so, in place of a table header with nothing under it.
TEST_F(RadsearchCliTest, EmptyListsSaySo) {
  Result r = Cli("jobs list" + trainer_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "the trainer has no jobs\n");
  testing::ScratchDir empty;
  planner::PlannerOptions po;
  po.listen = "127.0.0.1:0";
  po.store_dir = empty.str();
  std::unique_ptr<planner::PlannerServer> bare = *planner::PlannerServer::Create(po);
  r = Cli("models list --server 127.0.0.1:" + std::to_string(bare->port()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "the planner's model store holds no models\n");
  r = Cli("models list --json --server 127.0.0.1:" + std::to_string(bare->port()));
  EXPECT_EQ(nlohmann::json::parse(r.out), nlohmann::json::array());
}

TEST_F(RadsearchCliTest, FinetuneWaitThenThePlannerServesTheLayout) {
  Result r = Cli("finetune --layout one-wall --episodes 20 --wait --json" + trainer_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json job = nlohmann::json::parse(r.out);
  EXPECT_EQ(job["state"], "succeeded");
  EXPECT_EQ(job["result_version"], 2);
  r = Cli("jobs list --json" + trainer_addr_);
  EXPECT_EQ(nlohmann::json::parse(r.out).size(), 1u);
  r = Cli("jobs show " + job["job_id"].get<std::string>() + trainer_addr_);
  EXPECT_EQ(r.code, 0);
  r = Cli("jobs cancel " + job["job_id"].get<std::string>() + trainer_addr_);
  EXPECT_EQ(r.code, 1);  // Already ended.
  // The planner picks the version up and serves it for one-wall only.
  for (int i = 0; i < 100 && planner_->registry().List().size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r = Cli("search --layout one-wall --source 8,2 --intensity 2000 --json" + planner_addr_);
  EXPECT_EQ(nlohmann::json::parse(r.out)["model_version"], 2);
  r = Cli("search --layout empty --source 8,2 --intensity 2000 --json" + planner_addr_);
  EXPECT_EQ(nlohmann::json::parse(r.out)["model_version"], 1);
}

TEST_F(RadsearchCliTest, BenchPrintsLatencyAndThroughput) {
  const Result r = Cli("bench --sessions 4 --seconds 0.3 --json" + planner_addr_);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["observations"].get<int>(), 0);
  EXPECT_EQ(j["errors"], 0);
  EXPECT_GT(j["observe_latency_us"]["p50"].get<double>(), 0.0);
}

}  // namespace
}  // namespace radsearch::client
