#include "models/store/shipped_data.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/scratch_dir.h"

namespace radsearch {
namespace {

namespace fs = std::filesystem;

TEST(ShippedDataDirTest, AnInstalledBinaryReadsItsOwnShareFolder) {
  testing::ScratchDir dir;
  const fs::path prefix = fs::path(dir.str()) / "usr";
  fs::create_directories(prefix / "bin");
  fs::create_directories(prefix / "share" / "radsearch" / "layouts");
  const std::string exe = (prefix / "bin" / "radsearch").string();
  EXPECT_EQ(ShippedDataDir("layouts", "/src/models/layouts", exe),
            (prefix / "share" / "radsearch" / "layouts").string());
  // A folder the installation lacks falls back to the source tree's.
  EXPECT_EQ(ShippedDataDir("pretrained", "/src/models/pretrained", exe), "/src/models/pretrained");
}

TEST(ShippedDataDirTest, ABuildTreeBinaryReadsTheSourceTree) {
  // This test runs from the build tree, where no share/radsearch lies beside its folder.
  EXPECT_EQ(ShippedDataDir("pretrained", "/src/models/pretrained"), "/src/models/pretrained");
  testing::ScratchDir dir;
  EXPECT_EQ(ShippedDataDir("layouts", "/src/models/layouts", dir.str() + "/bin/radsearch"),
            "/src/models/layouts");
}

}  // namespace
}  // namespace radsearch
