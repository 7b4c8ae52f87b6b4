#include "server/common/log_budget.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace radsearch::server {
namespace {

// A clock that moves only when told.
struct FakeClock {
  absl::Time t = absl::UnixEpoch();
  LogBudget::Options Budget(int burst, double lines_per_second) {
    return {burst, lines_per_second, [this] { return t; }};
  }
};

TEST(LogBudgetTest, ABurstIsLoggedThenTheRestAreCounted) {
  FakeClock clock;
  LogBudget budget(clock.Budget(3, 1.0));
  int64_t unlogged = -1;
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(budget.Take(&unlogged)) << i;
    EXPECT_EQ(unlogged, 0);
  }
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(budget.Take(&unlogged)) << i;

  // Half a line back is not a line; a whole one is, and it tells of the five.
  clock.t += absl::Milliseconds(500);
  EXPECT_FALSE(budget.Take(&unlogged));
  clock.t += absl::Milliseconds(500);
  ASSERT_TRUE(budget.Take(&unlogged));
  EXPECT_EQ(unlogged, 6);
  EXPECT_FALSE(budget.Take(&unlogged));
}

TEST(LogBudgetTest, AQuietSpellRefillsUpToTheBurstAndNoMore) {
  FakeClock clock;
  LogBudget budget(clock.Budget(4, 2.0));
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(budget.Take());
  ASSERT_FALSE(budget.Take());
  clock.t += absl::Hours(1);
  int64_t unlogged = -1;
  ASSERT_TRUE(budget.Take(&unlogged));
  EXPECT_EQ(unlogged, 1);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(budget.Take(&unlogged)) << i;
  EXPECT_FALSE(budget.Take());

  // Two lines a second: a second and a half gives three.
  clock.t += absl::Milliseconds(1500);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(budget.Take()) << i;
  EXPECT_FALSE(budget.Take());
}

TEST(LogBudgetTest, AClockThatStepsBackGivesNothingBack) {
  FakeClock clock;
  LogBudget budget(clock.Budget(1, 1.0));
  ASSERT_TRUE(budget.Take());
  clock.t -= absl::Hours(1);
  EXPECT_FALSE(budget.Take());
  clock.t += absl::Milliseconds(999);
  EXPECT_FALSE(budget.Take());
  clock.t += absl::Milliseconds(1);
  EXPECT_TRUE(budget.Take());
}

TEST(LogBudgetTest, RefillGivesAFullBurstAndForgetsTheUnlogged) {
  FakeClock clock;
  LogBudget budget(clock.Budget(2, 1.0));
  for (int i = 0; i < 5; ++i) budget.Take();
  budget.Refill();
  int64_t unlogged = -1;
  EXPECT_TRUE(budget.Take(&unlogged));
  EXPECT_EQ(unlogged, 0);
  EXPECT_TRUE(budget.Take());
  EXPECT_FALSE(budget.Take());
}

TEST(LogBudgetTest, TheUnloggedCountIsHandedOverOnce) {
  FakeClock clock;
  LogBudget budget(clock.Budget(2, 1.0));
  EXPECT_EQ(budget.TakeUnlogged(), 0);
  for (int i = 0; i < 5; ++i) budget.Take();
  EXPECT_EQ(budget.TakeUnlogged(), 3);
  EXPECT_EQ(budget.TakeUnlogged(), 0);
  // It costs no line, and the next line logged does not count those three again.
  EXPECT_FALSE(budget.Take());
  clock.t += absl::Seconds(1);
  int64_t unlogged = -1;
  ASSERT_TRUE(budget.Take(&unlogged));
  EXPECT_EQ(unlogged, 1);
}

TEST(LogBudgetTest, ThreadsTakingAtOnceGetTheBurstBetweenThem) {
  FakeClock clock;
  LogBudget budget(clock.Budget(50, 1.0));
  std::vector<int> taken(8, 0);
  std::vector<std::thread> threads;
  threads.reserve(taken.size());
  for (int& n : taken) {
    threads.emplace_back([&budget, &n] {
      for (int i = 0; i < 100; ++i) n += budget.Take() ? 1 : 0;
    });
  }
  for (std::thread& t : threads) t.join();
  int total = 0;
  for (int n : taken) total += n;
  EXPECT_EQ(total, 50);
  clock.t += absl::Seconds(1);
  int64_t unlogged = -1;
  ASSERT_TRUE(budget.Take(&unlogged));
  EXPECT_EQ(unlogged, 750);
}

}  // namespace
}  // namespace radsearch::server
