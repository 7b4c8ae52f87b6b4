// The radsearch-trainer binary's command line: --help, and one-line errors with exit code 2
// for bad or missing flags (it never starts serving on them).
#include <gtest/gtest.h>

#include <string>

#include "tests/support/run_command.h"
#include "tests/support/scratch_dir.h"

namespace radsearch::trainer {
namespace {

TEST(RadsearchTrainerMainTest, HelpDescribesTheServer) {
  const testing::CommandResult r = testing::RunCommand(RADSEARCH_TRAINER_BIN " --help");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("radsearch-trainer: the fine-tuning server"), std::string::npos);
  EXPECT_NE(r.out.find("--max-queued"), std::string::npos);
  EXPECT_NE(r.out.find("--tls-client-ca"), std::string::npos);
  const testing::CommandResult v = testing::RunCommand(RADSEARCH_TRAINER_BIN " --version");
  EXPECT_TRUE(testing::IsVersionLine(v, "radsearch-trainer")) << v.out << v.err;
}

TEST(RadsearchTrainerMainTest, BadFlagsAreOneLineErrorsWithCodeTwo) {
  // Should a case parse after all, the trainer serves on loopback from a scratch store and is
  // stopped after 10 s (exit code 124, not a usage error).
  const testing::ScratchDir dir;
  const std::string store = " --store " + dir.str();
  struct Case {
    std::string args;
    const char* says;
  };
  for (const Case& c :
       {Case{"", "--store is required"},
        Case{store + " --max-queued 0", "--max-queued: must be a number > 0, got '0'"},
        Case{store + " --threads 99", "--threads"},
        Case{store + " --recipe /no/such/recipe.json", "/no/such/recipe.json"},
        Case{store + " --tls-key trainer.key", "--tls-key requires --tls-cert"}}) {
    const testing::CommandResult r = testing::RunCommand(
        std::string("timeout 10 " RADSEARCH_TRAINER_BIN " --listen 127.0.0.1:0") + c.args);
    EXPECT_TRUE(testing::IsUsageError(r, "radsearch-trainer")) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace radsearch::trainer
