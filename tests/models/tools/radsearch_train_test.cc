// Runs the radsearch-train binary as a user would: help, a tiny training run, fine-tuning
// from a base model, the benchmark, and errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/run_command.h"
#include "tests/support/test_store.h"

namespace radsearch {
namespace {

testing::CommandResult Train(const std::string& args) {
  return testing::RunCommand(std::string(RADSEARCH_TRAIN_BIN) + " " + args);
}

// A recipe that trains in a fraction of a second; `extra` adds keys (e.g. a network).
std::string WriteTinyConfig(const std::string& path, const std::string& extra = "") {
  std::ofstream(path) << R"({"episodes": 4, "batch_size": 8, "learning_starts": 16,
    "replay_capacity": 1000, "max_steps": 20, "eval_episodes": 2, "eval_every_episodes": 2,
    "validate_every_episodes": 4, "checkpoint_every_episodes": 2, "threads": 1)"
                      << extra << "}";
  return path;
}

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(RadsearchTrainTest, HelpExplainsTheOptions) {
  const testing::CommandResult r = Train("--help");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* flag : {"--config", "--out", "--resume", "--base", "--benchmark", "--publish"}) {
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
  }
  const testing::CommandResult v = Train("--version");
  EXPECT_TRUE(testing::IsVersionLine(v, "radsearch-train")) << v.out << v.err;
}

TEST(RadsearchTrainTest, ATinyRunWritesItsFilesAndAFourPlaneBaseFineTunes) {
  const testing::ScratchDir dir;
  const std::string run = dir.str() + "/run";
  const std::string four =
      WriteTinyConfig(dir.str() + "/four.json", R"(, "network": {"input_channels": 4})");
  testing::CommandResult r = Train("--config " + four + " --out " + run + " --seed 3");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f :
       {"config.json", "curve.csv", "checkpoint.bin", "best.rsqn", "last.rsqn", "summary.json"}) {
    EXPECT_TRUE(std::filesystem::exists(run + "/" + f)) << f;
  }
  EXPECT_EQ(ReadJson(run + "/config.json")["network"]["input_channels"], 4);

  // A recipe without a network of its own takes the base's architecture ...
  const std::string plain = WriteTinyConfig(dir.str() + "/plain.json");
  r = Train("--config " + plain + " --base " + run + "/best.rsqn --out " + dir.str() + "/tuned");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ReadJson(dir.str() + "/tuned/config.json")["network"]["input_channels"], 4);
  // ... while one that names a different network is refused, saying why.
  const std::string three =
      WriteTinyConfig(dir.str() + "/three.json", R"(, "network": {"input_channels": 3})");
  r = Train("--config " + three + " --base " + run + "/best.rsqn --out " + dir.str() + "/bad");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("differs"), std::string::npos) << r.err;
}

TEST(RadsearchTrainTest, AFivePlaneRunPublishesWithTheCommandThatTrainedIt) {
  const testing::ScratchDir dir;
  const std::string run = dir.str() + "/run";
  const std::string five =
      WriteTinyConfig(dir.str() + "/five.json", R"(, "network": {"input_channels": 5})");
  const std::string args = "--config " + five + " --out " + run + " --seed 4";
  testing::CommandResult r = Train(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("12x12x5"), std::string::npos) << r.err;  // The banner names it.
  r = Train("--publish " + run + " --store " + dir.str() + "/store --model tiny " +
            "--publish-searches 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json meta = ReadJson(dir.str() + "/store/tiny/1/metadata.json");
  EXPECT_EQ(meta["training"]["command"], "radsearch-train " + args);
  EXPECT_EQ(meta["architecture"].get<std::string>().rfind("12x12x5", 0), 0u) << meta.dump();
  EXPECT_EQ(meta["evaluation"].size(), 4u);
  EXPECT_EQ(meta["evaluation"][0]["searches"], 2);
}

TEST(RadsearchTrainTest, BenchmarkPrintsTheLearnerFigures) {
  const testing::CommandResult r = Train("--benchmark --benchmark-seconds 0.05 --threads 2");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* figure :
       {"environment steps/s", "single-state inference", "double-DQN updates/s (batch 32",
        "2 learner threads", "replay memory for 2,500,000 transitions",
        "source-plane update per move"}) {
    EXPECT_NE(r.out.find(figure), std::string::npos) << figure << "\n" << r.out;
  }
}

TEST(RadsearchTrainTest, BadInputIsAClearError) {
  const testing::ScratchDir dir;
  std::ofstream(dir.str() + "/typo.json") << R"({"gama": 0.9})";
  testing::CommandResult r = Train("--config " + dir.str() + "/typo.json --out " + dir.str());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("gama"), std::string::npos) << r.err;
  r = Train("--config /nonexistent.json --out " + dir.str());
  EXPECT_EQ(r.code, 1);
  r = Train("--out " + dir.str() + "/x --base /nonexistent.rsqn");
  EXPECT_EQ(r.code, 1);
  EXPECT_FALSE(r.err.empty());
}

}  // namespace
}  // namespace radsearch
