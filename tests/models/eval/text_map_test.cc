#include "models/eval/text_map.h"

#include <gtest/gtest.h>

namespace radsearch {
namespace {

TEST(TextMapTest, DrawsWallsPathAndMarks) {
  const Area area = *Area::FromLayoutText("...\n.#.\n...\n");
  MapMarks marks;
  marks.path = {{{0, 0}, 1, 1}, {{1, 0}, 1, 1}, {{2, 0}, 1, 1}, {{2, 1}, 1, 1}};
  marks.source = Point{1.9, 2.2};
  const std::string map = DrawSearchMap(area, marks);
  EXPECT_EQ(map.substr(0, map.find("    0")),
            "  2 . . *\n"
            "  1 . # D\n"
            "  0 S o o\n");
  EXPECT_NE(map.find("S start"), std::string::npos);
}

TEST(TextMapTest, EstimateShownOnlyWithSignal) {
  const Area area = Area::Empty(3, 3);
  MapMarks marks;
  SourceEstimate e;
  e.position = {2, 2};
  e.has_signal = false;
  marks.estimate = e;
  EXPECT_EQ(DrawSearchMap(area, marks).find('E'), DrawSearchMap(area, marks).find("E estimate"));
  marks.estimate->has_signal = true;
  EXPECT_EQ(DrawSearchMap(area, marks).substr(0, 10), "  2 . . E\n");
}

TEST(TextMapTest, DrawsExtraMovesPerNode) {
  const Area area = *Area::FromLayoutText("...\n.#.\n...\n");
  NodeExtraMoves m;
  m.searches.assign(9, 0);
  m.mean_extra.assign(9, 0.0);
  m.searches[area.Index({2, 2})] = 2;
  m.mean_extra[area.Index({2, 2})] = 4.0;
  m.searches[area.Index({0, 1})] = 1;
  m.mean_extra[area.Index({0, 1})] = 12.34;
  const std::string map = DrawExtraMovesMap(area, m);
  EXPECT_EQ(map.substr(0, map.find("\n    ")),
            "  2     .     .   4.0\n"
            "  1  12.3     #     .\n"
            "  0     .     .     .");
  EXPECT_NE(map.find("# wall"), std::string::npos);
}

}  // namespace
}  // namespace radsearch
