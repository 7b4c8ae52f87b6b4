#include "tests/support/scratch_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace radsearch::testing {
namespace {

TEST(ScratchPathForTest, KeepsOnlySafeCharacters) {
  const std::filesystem::path p = ScratchPathFor("Planes/TrainerPlanesTest", "Learns/0 x.y");
  EXPECT_EQ(p.parent_path(), std::filesystem::temp_directory_path());
  EXPECT_EQ(p.filename().string().rfind("radsearch_Planes_TrainerPlanesTest_Learns_0_x_y_", 0), 0u)
      << p;
}

class ScratchDirParamTest : public ::testing::TestWithParam<int> {};

// A parameterised test's names hold slashes: its folder must still sit directly under the
// temporary folder and leave nothing behind.
TEST_P(ScratchDirParamTest, SitsUnderTheTemporaryFolderAndLeavesNothing) {
  std::filesystem::path path;
  {
    const ScratchDir dir;
    path = dir.path();
    EXPECT_EQ(path.parent_path(), std::filesystem::temp_directory_path());
    EXPECT_TRUE(std::filesystem::is_directory(path));
    EXPECT_TRUE(std::filesystem::is_empty(path));
    std::ofstream(path / "file") << "x";
    std::filesystem::create_directories(path / "sub" / "deeper");
  }
  EXPECT_FALSE(std::filesystem::exists(path)) << path;
}

TEST_P(ScratchDirParamTest, StartsEmptyWhereAnEarlierRunLeftFiles) {
  const std::filesystem::path path = ScratchDir().path();
  std::filesystem::create_directories(path / "stale");
  const ScratchDir dir;
  EXPECT_EQ(dir.path(), path);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

INSTANTIATE_TEST_SUITE_P(Twice, ScratchDirParamTest, ::testing::Values(1, 2));

}  // namespace
}  // namespace radsearch::testing
