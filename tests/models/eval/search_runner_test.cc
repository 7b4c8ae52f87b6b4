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

// Records the background the policy was told at Reset.
class BackgroundProbe : public Policy {
 public:
  std::string name() const override { return "probe"; }
  absl::Status Reset(const Area&, const SearchSetup& setup) override {
    told = setup.background_cps;
    return absl::OkStatus();
  }
  std::optional<Move> NextMove(const SearchState&) override { return std::nullopt; }
  std::optional<double> LearnedBackground(const SearchState&) override { return learned; }
  double told = 0.0;
  std::optional<double> learned;  // What it says it has learned.
};

TEST(SearchRunnerTest, TellsThePolicyAndTheEstimateTheBackgroundTheyAreGiven) {
  // The source is far and weak: the first measurement is almost background alone.
  const EpisodeSpec spec{{0, 0}, {9.2, 9.1}, 10, 3};
  SearchOptions o;
  o.env.background_cps = 400.0;
  o.env.max_steps = 1;
  BackgroundProbe probe;
  absl::StatusOr<SearchRecord> truth = RunSearch(Area::Empty(10, 10), spec, probe, 1, o);
  ASSERT_TRUE(truth.ok()) << truth.status();
  EXPECT_EQ(probe.told, 400.0);
  ASSERT_TRUE(truth->estimate.has_value());
  EXPECT_FALSE(truth->estimate->has_signal);

  // Told a background of 100 cps, the same 400-odd counts look like a strong source.
  o.told_background_cps = 100.0;
  absl::StatusOr<SearchRecord> told = RunSearch(Area::Empty(10, 10), spec, probe, 1, o);
  ASSERT_TRUE(told.ok()) << told.status();
  EXPECT_EQ(probe.told, 100.0);
  EXPECT_EQ(told->path.front().counts, truth->path.front().counts);
  ASSERT_TRUE(told->estimate.has_value());
  EXPECT_TRUE(told->estimate->has_signal);

  // A policy that has learned the background gives it to the estimate.
  probe.learned = 400.0;
  absl::StatusOr<SearchRecord> learned = RunSearch(Area::Empty(10, 10), spec, probe, 1, o);
  ASSERT_TRUE(learned.ok()) << learned.status();
  ASSERT_TRUE(learned->estimate.has_value());
  EXPECT_FALSE(learned->estimate->has_signal);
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
