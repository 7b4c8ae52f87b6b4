#include "models/experiments/reproduce.h"

#include <gtest/gtest.h>

#include <fstream>

#include "models/nn/binary_io.h"
#include "tests/support/test_store.h"

namespace radsearch::experiments {
namespace {

ReproduceOptions Quick(const std::string& out, const std::string& only) {
  ReproduceOptions o;
  o.out_dir = out;
  o.layout_dir = RADSEARCH_LAYOUT_DIR;
  o.only = only;
  o.quick = true;
  o.command = "test";
  o.navigators = {"gradient", "oracle"};
  return o;
}

TEST(ReproduceTest, EstimateWritesItsTableAndReport) {
  testing::ScratchDir dir;
  ASSERT_TRUE(Reproduce(Quick(dir.str(), "estimate")).ok());
  const std::string csv = *nn::ReadFile(dir.str() + "/estimate.csv");
  // Header plus 9 positions for each of dqn, gradient, uniform1..3.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 9 * 5);
  const std::string report = *nn::ReadFile(dir.str() + "/REPORT.md");
  EXPECT_NE(report.find("paper Table 1"), std::string::npos);
  EXPECT_NE(report.find("| uniform3 |"), std::string::npos);
  EXPECT_NE(report.find("Seed: 1 (--quick"), std::string::npos);
  EXPECT_NE(report.find("The figures are exact for this machine's CPU."), std::string::npos);
  EXPECT_EQ(report.find("trap1"), std::string::npos);
}

TEST(ReproduceTest, TrapOneHasAPlotAndExamplePaths) {
  testing::ScratchDir dir;
  ASSERT_TRUE(Reproduce(Quick(dir.str(), "trap1")).ok());
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "trap1.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "trap1-path-trap1-8m-gradient.svg"));
  const std::string csv = *nn::ReadFile(dir.str() + "/trap1.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 5 * 2);
  // The oracle walks straight up the free column: never below y = 4 after its first moves.
  EXPECT_NE(csv.find("trap1-0m,oracle,5,0.4"), std::string::npos) << csv;
}

TEST(ReproduceTest, UnknownExperimentIsAnError) {
  testing::ScratchDir dir;
  const absl::Status s = Reproduce(Quick(dir.str(), "figure-99"));
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_NE(s.message().find("trap2"), std::string::npos);
}

}  // namespace
}  // namespace radsearch::experiments
