// Runs the radsearch-lab binary as a user would and checks its output contract.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/run_command.h"

namespace {

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout and, with merge_stderr, stderr.
};

RunResult RunLab(const std::string& args, bool merge_stderr = false) {
  const radsearch::testing::CommandResult c =
      radsearch::testing::RunCommand(std::string(RADSEARCH_LAB_BIN) + " " + args);
  return {c.code, merge_stderr ? c.out + c.err : c.out};
}

TEST(RadsearchLabTest, SimulateJsonContract) {
  const RunResult r = RunLab(
      "simulate --layout one-wall --start 0,0 --source 7.2,8.1 --intensity 2000 "
      "--policy oracle --seed 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["policy"], "oracle");
  EXPECT_EQ(j["found"], true);
  EXPECT_EQ(j["steps"], 15);
  ASSERT_EQ(j["path"].size(), 16u);
  EXPECT_EQ(j["path"][0]["x"], 0);
  EXPECT_EQ(j["path"][0]["y"], 0);
  EXPECT_TRUE(j["path"][0]["counts"].is_number());
  ASSERT_TRUE(j["estimate"].is_object());
  for (const char* k : {"x", "y", "intensity", "sigma_x", "sigma_y", "sigma_intensity"}) {
    EXPECT_TRUE(j["estimate"].contains(k)) << k;
  }
}

// A generated site is a layout file the other commands search; the strongest source modelled
// runs to the end, and a stronger one is refused before any search.
TEST(RadsearchLabTest, LayoutsWritesASiteThatEvaluateSearches) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("radsearch-lab-layouts-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "floor.txt").string();
  RunResult r = RunLab("layouts --family floor --size 24 --seed 2 --out " + file, true);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("floor, 24 x 24"), std::string::npos) << r.out;
  EXPECT_EQ(RunLab("layouts --family floor --size 24 --seed 2").out,
            RunLab("layouts --family floor --width 24 --height 24 --seed 2").out);
  r = RunLab("evaluate --layout " + file + " --policy oracle --episodes 5 --intensity 1e7", true);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("found 5"), std::string::npos) << r.out;
  r = RunLab("evaluate --layout " + file + " --policy oracle --episodes 5 --intensity 2e7", true);
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("is above the 1e+07 cps the simulator models"), std::string::npos) << r.out;
  r = RunLab("layouts --family castle", true);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("the families are open, obstacles, floor and warehouse"), std::string::npos)
      << r.out;
  std::filesystem::remove_all(dir);
}

TEST(RadsearchLabTest, AnIntensityRangeBoundsThePosteriorAndTheEstimate) {
  const std::string common =
      "simulate --layout empty --source 6.3,4.6 --intensity 500 --policy bayes --seed 2 --json";
  const RunResult untold = RunLab(common);
  ASSERT_EQ(untold.exit_code, 0) << untold.out;
  EXPECT_NEAR(nlohmann::json::parse(untold.out)["estimate"]["intensity"].get<double>(), 500.0,
              100.0);
  // Told a range the source is not in, the estimate keeps to it.
  const RunResult told = RunLab(common + " --intensity-range 1500,1700");
  ASSERT_EQ(told.exit_code, 0) << told.out;
  const double intensity = nlohmann::json::parse(told.out)["estimate"]["intensity"].get<double>();
  EXPECT_GE(intensity, 1500.0);
  EXPECT_LE(intensity, 1700.0);
  const RunResult bad = RunLab(common + " --intensity-range 1700,1500", /*merge_stderr=*/true);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.out.find("0 < min < max"), std::string::npos) << bad.out;
  const RunResult other =
      RunLab("simulate --layout empty --source 6.3,4.6 --policy gradient --intensity-range 10,20",
             /*merge_stderr=*/true);
  EXPECT_NE(other.exit_code, 0);
  EXPECT_NE(other.out.find("takes no intensity range"), std::string::npos) << other.out;
}

TEST(RadsearchLabTest, AToldBackgroundChangesWhatTheSearchBelievesNotWhatItMeasures) {
  const std::string common =
      "simulate --layout empty --source 6.3,4.6 --intensity 500 --policy oracle --seed 2 --json";
  const nlohmann::json truth = nlohmann::json::parse(RunLab(common).out);
  const nlohmann::json low = nlohmann::json::parse(RunLab(common + " --told-background 12.5").out);
  ASSERT_EQ(truth["path"].size(), low["path"].size());
  for (size_t i = 0; i < truth["path"].size(); ++i) {
    EXPECT_EQ(truth["path"][i]["counts"], low["path"][i]["counts"]) << i;
  }
  // The counts the told background leaves over are put down to the source.
  EXPECT_GT(low["estimate"]["intensity"].get<double>(),
            truth["estimate"]["intensity"].get<double>() * 1.1);
  const RunResult bad = RunLab(common + " --told-background 0", /*merge_stderr=*/true);
  EXPECT_NE(bad.exit_code, 0);
  // Only a navigator that learns the background takes an uncertainty about it.
  const RunResult known = RunLab(
      "simulate --layout empty --source 6.3,4.6 --policy gradient --background-uncertainty 0.2",
      /*merge_stderr=*/true);
  EXPECT_NE(known.exit_code, 0);
  EXPECT_NE(known.out.find("takes the background as known"), std::string::npos) << known.out;
  const RunResult learned = RunLab(
      "simulate --layout empty --source 6.3,4.6 --policy bayes --told-background 18 "
      "--background-uncertainty 0.2 --json");
  ASSERT_EQ(learned.exit_code, 0) << learned.out;
  EXPECT_TRUE(nlohmann::json::parse(learned.out)["found"].get<bool>());
}

TEST(RadsearchLabTest, SimulateAcceptsEqualsFormAndNegativeCoordinates) {
  const RunResult r = RunLab(
      "simulate --layout=empty --source=-0.3,4 --intensity=800 --policy=gradient "
      "--max-steps=30 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_LE(j["steps"].get<int>(), 30);
  const RunResult spaced = RunLab("simulate --layout empty --source -0.3,4 --intensity 800 --json");
  EXPECT_EQ(spaced.exit_code, 0) << spaced.out;
}

TEST(RadsearchLabTest, SimulateDrawsAMapWithoutJson) {
  const RunResult r =
      RunLab("simulate --layout one-wall --source 8.2,1.3 --intensity 1000 --policy uniform1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("  0 S"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find('#'), std::string::npos);
  EXPECT_NE(r.out.find("estimate"), std::string::npos);
}

TEST(RadsearchLabTest, EvaluateShowsTheExtraMovesPerSourceNode) {
  const std::string common =
      "evaluate --layout one-wall --intensity 1000 --episodes 40 --seed 2 --policy gradient "
      "--by-source-node";
  const RunResult text = RunLab(common);
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("mean extra moves by the source's node"), std::string::npos) << text.out;
  int walls = 0;  // The wall's six nodes, one field each.
  for (size_t at = text.out.find("     #"); at != std::string::npos;
       at = text.out.find("     #", at + 1)) {
    ++walls;
  }
  EXPECT_EQ(walls, 6) << text.out;
  const RunResult json = RunLab(common + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.out;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  const nlohmann::json& searches = j["by_source_node"]["searches"];
  const nlohmann::json& extra = j["by_source_node"]["mean_extra_moves"];
  ASSERT_EQ(searches.size(), 10u);
  int total = 0;
  double weighted = 0.0;
  for (int y = 0; y < 10; ++y) {
    ASSERT_EQ(searches[y].size(), 10u);
    for (int x = 0; x < 10; ++x) {
      const int n = searches[y][x];
      total += n;
      EXPECT_EQ(extra[y][x].is_null(), n == 0) << x << "," << y;
      if (n > 0) weighted += n * extra[y][x].get<double>();
    }
  }
  EXPECT_EQ(searches[0][0], 0);  // The start.
  EXPECT_EQ(searches[3][5], 0);  // A wall node.
  EXPECT_EQ(total, 40);
  // The map splits the summary's extra moves among the nodes.
  EXPECT_NEAR(weighted / 40, j["mean_steps"].get<double>() - j["mean_oracle_steps"].get<double>(),
              1e-9);
}

TEST(RadsearchLabTest, EvaluateJsonContractAndPairedSeeds) {
  const std::string common =
      "evaluate --layout empty --start 0,0 --intensity 1000 --episodes 30 --seed 5 --json";
  const RunResult g = RunLab(common + " --policy gradient");
  const RunResult o = RunLab(common + " --policy oracle");
  ASSERT_EQ(g.exit_code, 0) << g.out;
  ASSERT_EQ(o.exit_code, 0) << o.out;
  const nlohmann::json jg = nlohmann::json::parse(g.out);
  const nlohmann::json jo = nlohmann::json::parse(o.out);
  for (const char* k : {"episodes", "found", "failure_rate", "mean_steps", "mean_steps_found",
                        "mean_oracle_steps"}) {
    EXPECT_TRUE(jg.contains(k)) << k;
  }
  EXPECT_EQ(jg["episodes"], 30);
  EXPECT_EQ(jg["mean_oracle_steps"], jo["mean_oracle_steps"]);
  EXPECT_EQ(jo["mean_steps"], jo["mean_oracle_steps"]);
}

TEST(RadsearchLabTest, DqnUsesTheShippedModelByDefault) {
  const RunResult r =
      RunLab("simulate --layout empty --source 6.2,7.1 --intensity 3000 --policy dqn --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["policy"], "dqn");
  EXPECT_TRUE(j["found"].get<bool>());
  // The default is the newest shipped version.
  int newest = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(RADSEARCH_PRETRAINED_DIR) + "/dqn-sites")) {
    newest = std::max(newest, std::atoi(e.path().filename().c_str()));
  }
  const RunResult named = RunLab(std::string("simulate --layout empty --source 6.2,7.1 --intensity "
                                             "3000 --policy dqn --json --model ") +
                                 RADSEARCH_PRETRAINED_DIR + "/dqn-sites/" + std::to_string(newest));
  ASSERT_EQ(named.exit_code, 0) << named.out;
  EXPECT_EQ(nlohmann::json::parse(named.out)["path"], j["path"]);
  const RunResult missing = RunLab(
      "simulate --layout empty --source 6.2,7.1 --intensity 3000 --policy dqn --model "
      "/nonexistent.rsqn",
      true);
  EXPECT_EQ(missing.exit_code, 1);
}

TEST(RadsearchLabTest, BayesSearchesTheTrapArea) {
  const RunResult r =
      RunLab("simulate --layout trap2 --source 0.2,8.8 --intensity 1000 --policy bayes --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["found"].get<bool>());
}

TEST(RadsearchLabTest, BadInputFailsWithOneLine) {
  const char* kBad[] = {
      "simulate --layout nowhere --source 1,1 --intensity 100",
      "simulate --layout empty --source 1 --intensity 100",
      "simulate --layout empty --source 12,1 --intensity 100",
      "simulate --layout empty --source 1,1 --intensity -5",
      "simulate --layout empty --source 1,1 --intensity abc",
      "simulate --layout empty --source 1,1 --intensity 100 --policy astar",
      "simulate --layout empty --source 1,1 --intensity 100 --bogus",
      "simulate --layout empty --start 20,0 --source 1,1 --intensity 100",
      "evaluate --layout empty --intensity 100 --episodes 0",
      "frobnicate",
  };
  for (const char* args : kBad) {
    const RunResult r = RunLab(args, /*merge_stderr=*/true);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_GT(r.exit_code, 0) << args << " crashed";
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << ":\n" << r.out;
  }
}

TEST(RadsearchLabTest, TuneGradientReportsEveryTemperature) {
  const RunResult r = RunLab(
      "tune-gradient --layout one-wall --intensity 1000 --episodes 20 --q-values 0.16,0.35 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["results"].size(), 2u);
  EXPECT_EQ(j["results"][1]["q"], 0.35);
  EXPECT_TRUE(j["best_q"] == 0.16 || j["best_q"] == 0.35);
  EXPECT_TRUE(j["results"][0].contains("found_within"));
}

TEST(RadsearchLabTest, EvaluateEstimatesAFixedSource) {
  const RunResult r = RunLab(
      "evaluate --layout empty --intensity 500 --source 5.2,7.8 --episodes 10 --policy uniform3 "
      "--estimate --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["estimate_error"]["with_signal"], 10);
  EXPECT_LT(j["estimate_error"]["x"].get<double>(), 0.1);
  // The scan runs its whole pattern: its lanes pass the source's node (5, 8) by.
  EXPECT_EQ(j["mean_search_steps"], 54.0);
  EXPECT_EQ(j["stopped"], 0);
  EXPECT_EQ(j["failure_rate"], 1.0);
  EXPECT_EQ(j["mean_steps"], 100.0);  // Failures count at the step limit.
}

TEST(RadsearchLabTest, HelpExplainsEveryCommand) {
  const RunResult r = RunLab("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* cmd : {"simulate", "evaluate", "tune-gradient", "policies"}) {
    EXPECT_NE(r.out.find(cmd), std::string::npos) << cmd;
  }
  const radsearch::testing::CommandResult v =
      radsearch::testing::RunCommand(std::string(RADSEARCH_LAB_BIN) + " --version");
  EXPECT_TRUE(radsearch::testing::IsVersionLine(v, "radsearch-lab")) << v.out << v.err;
  const RunResult s = RunLab("simulate --help");
  EXPECT_NE(s.out.find("--source"), std::string::npos);
  EXPECT_NE(s.out.find("--spread-weight"), std::string::npos);
  // tune-gradient runs the gradient search at its own q values: no navigator's settings.
  const RunResult t = RunLab("tune-gradient --help");
  EXPECT_NE(t.out.find("--q-values"), std::string::npos);
  for (const char* flag : {"--q ", "--spread-weight", "--intensity-range", "--model"}) {
    EXPECT_EQ(t.out.find(flag), std::string::npos) << flag;
  }
}

}  // namespace
