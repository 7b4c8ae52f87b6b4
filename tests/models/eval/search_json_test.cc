#include "models/eval/search_json.h"

#include <gtest/gtest.h>

#include <limits>

namespace radsearch {
namespace {

TEST(SearchJsonTest, SearchRecordFields) {
  SearchRecord r;
  r.policy = "gradient";
  r.found = true;
  r.steps = 1;
  r.path = {{{0, 0}, 30, 1}, {{1, 0}, 44, 1}};
  SourceEstimate e;
  e.position = {1.5, -0.25};
  e.intensity_cps = 900;
  e.sigma_x = 0.1;
  e.sigma_y = std::numeric_limits<double>::infinity();
  e.sigma_intensity = 20;
  e.has_signal = true;
  r.estimate = e;
  const nlohmann::json j = SearchRecordToJson(r);
  EXPECT_EQ(j["policy"], "gradient");
  EXPECT_EQ(j["found"], true);
  EXPECT_EQ(j["steps"], 1);
  ASSERT_EQ(j["path"].size(), 2u);
  EXPECT_EQ(j["path"][1]["x"], 1);
  EXPECT_EQ(j["path"][1]["y"], 0);
  EXPECT_EQ(j["path"][1]["counts"], 44.0);
  EXPECT_EQ(j["estimate"]["x"], 1.5);
  EXPECT_EQ(j["estimate"]["intensity"], 900.0);
  EXPECT_TRUE(j["estimate"]["sigma_y"].is_null());
  EXPECT_EQ(j["estimate"]["sigma_intensity"], 20.0);

  r.estimate->has_signal = false;
  EXPECT_TRUE(SearchRecordToJson(r)["estimate"].is_null());
}

TEST(SearchJsonTest, APathIsItsMeasurementsInOrder) {
  EXPECT_EQ(PathToJson({}), nlohmann::json::array());
  const nlohmann::json j = PathToJson({{{2, 3}, 25, 1}, {{2, 4}, 31, 2}});
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0], (nlohmann::json{{"x", 2}, {"y", 3}, {"counts", 25.0}}));
  EXPECT_EQ(j[1], (nlohmann::json{{"x", 2}, {"y", 4}, {"counts", 31.0}}));
}

TEST(SearchJsonTest, EvaluationFields) {
  const nlohmann::json j = EvaluationToJson(Summarize({{10, true, 5, 0}, {100, false, 7, 0}}));
  EXPECT_EQ(j["episodes"], 2);
  EXPECT_EQ(j["found"], 1);
  EXPECT_EQ(j["failure_rate"], 0.5);
  EXPECT_EQ(j["mean_steps"], 55.0);
  EXPECT_EQ(j["mean_steps_found"], 10.0);
  EXPECT_EQ(j["mean_oracle_steps"], 6.0);
}

TEST(SearchJsonTest, ExtraMovesAreIndexedByRowThenColumn) {
  const Area area = Area::Empty(3, 2);
  NodeExtraMoves m;
  m.searches = {0, 0, 2, 1, 0, 0};  // (2, 0) twice, (0, 1) once.
  m.mean_extra = {0.0, 0.0, 1.5, 4.0, 0.0, 0.0};
  const nlohmann::json j = ExtraMovesToJson(area, m);
  EXPECT_EQ(j["searches"], nlohmann::json::parse("[[0, 0, 2], [1, 0, 0]]"));
  EXPECT_EQ(j["mean_extra_moves"], nlohmann::json::parse("[[null, null, 1.5], [4.0, null, null]]"));
}

}  // namespace
}  // namespace radsearch
