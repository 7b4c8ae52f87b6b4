#include "models/experiments/sites.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace radsearch::experiments {
namespace {

TEST(SitesTest, AQuickRunMeasuresEveryFamilyAndTheGoals) {
  SitesOptions o;
  o.quick = true;
  o.sizes = {20};
  o.navigators = {"bayes", "dqn", "oracle"};
  int lines = 0;
  o.progress = [&lines](const std::string&) { ++lines; };
  absl::StatusOr<SitesReport> r = RunSites(o);
  ASSERT_TRUE(r.ok()) << r.status();
  const std::string& csv = r->files.at("sites.csv");
  // Header, bayes, dqn and oracle on 4 families, the scenes (each of them), 3 strong rows
  // each: the shipped dqn model searches every area up to 64 x 64.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4 * 3 + 3 + 3) << csv;
  EXPECT_NE(csv.find("floor,20,dqn,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("floor,20,bayes,1,3,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("rad-a2c,20,oracle,"), std::string::npos) << csv;
  EXPECT_NE(r->markdown.find("| floor | 20 |"), std::string::npos);
  EXPECT_EQ(r->markdown.find("n/a"), std::string::npos);  // Every navigator searched.
  for (const char* plot : {"sites-open.svg", "sites-obstacles.svg", "sites-floor.svg",
                           "sites-warehouse.svg", "sites-failures.svg"}) {
    EXPECT_NE(r->files.at(plot).find("<svg"), std::string::npos) << plot;
  }
  // Two goals per family but warehouses (failures only), two for the scenes, three strong.
  ASSERT_EQ(r->goals.size(), 3u * 2 + 1 + 2 + 3);
  for (const auto& row : r->goals) {
    ASSERT_EQ(row.size(), 4u);
    EXPECT_TRUE(row[3] == "met" || row[3] == "**not met**") << row[3];
  }
  EXPECT_EQ(lines, 4 + 2);
}

}  // namespace
}  // namespace radsearch::experiments
