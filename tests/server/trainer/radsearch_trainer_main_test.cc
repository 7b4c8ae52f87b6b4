// The radsearch-trainer binary's command line: --help, and one-line errors with exit code 2
// for bad or missing flags (it never starts serving on them).
#include <gtest/gtest.h>

#include <string>

#include "tests/support/run_command.h"

namespace radsearch::trainer {
namespace {

TEST(RadsearchTrainerMainTest, HelpDescribesTheServer) {
  const testing::CommandResult r = testing::RunCommand(RADSEARCH_TRAINER_BIN " --help");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("radsearch-trainer: the fine-tuning server"), std::string::npos);
  EXPECT_NE(r.out.find("--max-queued"), std::string::npos);
}

TEST(RadsearchTrainerMainTest, BadFlagsAreOneLineErrorsWithCodeTwo) {
  struct Case {
    const char* args;
    const char* says;
  };
  for (const Case& c :
       {Case{"--listen 127.0.0.1:0", "--store is required"},
        Case{"--store /tmp --max-queued 0", "--max-queued: must be a number > 0, got '0'"},
        Case{"--store /tmp --threads 99", "--threads"},
        Case{"--store /tmp --recipe /no/such/recipe.json", "/no/such/recipe.json"}}) {
    const testing::CommandResult r =
        testing::RunCommand(std::string(RADSEARCH_TRAINER_BIN " ") + c.args);
    EXPECT_TRUE(testing::IsUsageError(r, "radsearch-trainer")) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace radsearch::trainer
