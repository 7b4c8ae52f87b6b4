#include "models/policy/oracle_policy.h"

#include <gtest/gtest.h>

#include "models/eval/search_runner.h"

namespace radsearch {
namespace {

TEST(OraclePolicyTest, TakesTheShortestPathAroundWalls) {
  const Area area = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/one-wall.txt");
  OraclePolicy p;
  SearchOptions o;
  o.estimate = false;
  absl::StatusOr<SearchRecord> r = RunSearch(area, {{4, 0}, {6.2, 0.3}, 1000, 1}, p, 1, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->found);
  EXPECT_EQ(r->steps, 14);
  EXPECT_EQ(r->steps, r->oracle_steps);
}

TEST(OraclePolicyTest, NeedsTheTruth) {
  OraclePolicy p;
  EXPECT_EQ(p.Reset(Area::Empty(10, 10), {{0, 0}, std::nullopt, 1}).code(),
            absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace radsearch
