#include "server/common/periodic_task.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace radsearch::server {
namespace {

TEST(PeriodicTaskTest, RunsRepeatedlyAndNeverAfterDestruction) {
  std::atomic<int> calls{0};
  {
    PeriodicTask task(0.01, [&calls] { ++calls; });
    for (int i = 0; i < 500 && calls.load() < 3; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_GE(calls.load(), 3);
  }
  const int after = calls.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(calls.load(), after);
}

TEST(PeriodicTaskTest, ANonPositivePeriodRunsNothing) {
  std::atomic<int> calls{0};
  {
    PeriodicTask task(0.0, [&calls] { ++calls; });
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  EXPECT_EQ(calls.load(), 0);
}

TEST(PeriodicTaskTest, DestructionDoesNotWaitForThePeriod) {
  const auto t0 = std::chrono::steady_clock::now();
  {
    PeriodicTask task(3600.0, [] {});
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
}

}  // namespace
}  // namespace radsearch::server
