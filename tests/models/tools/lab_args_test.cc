#include "models/tools/lab_args.h"

#include <gtest/gtest.h>

namespace radsearch {
namespace {

TEST(LabArgsTest, ParsesPoints) {
  absl::StatusOr<Point> p = ParsePoint("-0.3,4");
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p->x, -0.3);
  EXPECT_DOUBLE_EQ(p->y, 4.0);
  EXPECT_TRUE(ParsePoint(" 1.5 , 2 ").ok());
  for (const char* bad : {"", "1", "1,2,3", "a,b", "1,", "nan,1", "inf,2"}) {
    EXPECT_FALSE(ParsePoint(bad).ok()) << bad;
  }
}

TEST(LabArgsTest, ParsesCells) {
  absl::StatusOr<Cell> c = ParseCell("3,-1");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(*c, (Cell{3, -1}));
  EXPECT_FALSE(ParseCell("1.5,2").ok());
  EXPECT_FALSE(ParseCell("x").ok());
}

TEST(LabArgsTest, LoadsShippedLayoutsByNameOrPath) {
  EXPECT_TRUE(LoadLayout("one-wall", RADSEARCH_LAYOUT_DIR).ok());
  EXPECT_TRUE(LoadLayout(RADSEARCH_LAYOUT_DIR "/trap2.txt", RADSEARCH_LAYOUT_DIR).ok());
  absl::StatusOr<Area> missing = LoadLayout("nowhere", RADSEARCH_LAYOUT_DIR);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("one-wall"), std::string::npos);
  const std::vector<std::string> names = ShippedLayouts(RADSEARCH_LAYOUT_DIR);
  EXPECT_EQ(names.size(), 8u);
}

}  // namespace
}  // namespace radsearch
