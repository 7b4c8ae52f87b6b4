#include "server/common/work_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

namespace radsearch::server {
namespace {

TEST(WorkPoolTest, RunsTheWorkInOrderOnItsThreads) {
  std::vector<int> done;
  std::mutex mu;
  {
    WorkPool pool(1, 100);
    EXPECT_EQ(pool.threads(), 1);
    for (int i = 0; i < 10; ++i) {
      ASSERT_TRUE(pool.TrySubmit([&, i] {
        std::lock_guard<std::mutex> lock(mu);
        done.push_back(i);
      }));
    }
  }  // Runs what is queued before it goes.
  EXPECT_EQ(done, std::vector<int>({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
}

TEST(WorkPoolTest, RefusesWorkPastItsQueue) {
  WorkPool pool(1, 2);
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> started;
  ASSERT_TRUE(pool.TrySubmit([&] {
    started.set_value();
    released.wait();
  }));
  started.get_future().wait();  // The thread is busy; the queue is empty.
  EXPECT_TRUE(pool.TrySubmit([] {}));
  EXPECT_TRUE(pool.TrySubmit([] {}));
  EXPECT_FALSE(pool.TrySubmit([] {}));
  release.set_value();
}

TEST(WorkPoolTest, HalfTheCpusIsAtLeastOne) { EXPECT_GE(HalfTheCpus(), 1); }

}  // namespace
}  // namespace radsearch::server
