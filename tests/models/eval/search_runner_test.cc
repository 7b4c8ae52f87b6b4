#include "models/eval/search_runner.h"

#include <gtest/gtest.h>

#include "models/policy/policy_registry.h"

namespace radsearch {
namespace {

TEST(SearchRunnerTest, RecordsEveryMeasurementAndEstimates) {
  absl::StatusOr<std::unique_ptr<Policy>> p = PolicyRegistry::Global().Create("oracle");
  ASSERT_TRUE(p.ok());
  SearchOptions o;
  absl::StatusOr<SearchRecord> r =
      RunSearch(Area::Empty(10, 10), {{0, 0}, {4.2, 3.1}, 2000, 9}, **p, 1, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->policy, "oracle");
  EXPECT_EQ(r->steps, 7);
  EXPECT_EQ(r->path.size(), 8u);
  EXPECT_EQ(r->path.front().position, (Cell{0, 0}));
  EXPECT_EQ(r->path.back().position, (Cell{4, 3}));
  EXPECT_TRUE(r->found);
  EXPECT_DOUBLE_EQ(r->total_reward, 7 * kRewardCloser);
  ASSERT_TRUE(r->estimate.has_value());
  EXPECT_TRUE(r->estimate->has_signal);
  EXPECT_NEAR(r->estimate->position.x, 4.2, 0.3);
  EXPECT_NEAR(r->estimate->position.y, 3.1, 0.3);
}

TEST(SearchRunnerTest, PassesErrorsThrough) {
  absl::StatusOr<std::unique_ptr<Policy>> p = PolicyRegistry::Global().Create("gradient");
  ASSERT_TRUE(p.ok());
  absl::StatusOr<SearchRecord> r =
      RunSearch(Area::Empty(10, 10), {{0, 0}, {40, 3}, 2000, 9}, **p, 1, SearchOptions{});
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace radsearch
