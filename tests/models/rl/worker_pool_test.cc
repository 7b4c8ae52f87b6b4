#include "models/rl/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>

namespace radsearch::rl {
namespace {

TEST(WorkerPoolTest, RunsEveryIndexOncePerCall) {
  WorkerPool pool(3);
  EXPECT_EQ(pool.size(), 3);
  std::vector<int> hits(3, 0);
  for (int round = 0; round < 200; ++round) {
    pool.Run([&](int i) { hits[i] += 1; });
  }
  EXPECT_EQ(hits, (std::vector<int>{200, 200, 200}));
}

TEST(WorkerPoolTest, SingleThreadRunsInline) {
  WorkerPool pool(1);
  int calls = 0;
  pool.Run([&](int i) {
    EXPECT_EQ(i, 0);
    ++calls;
  });
  EXPECT_EQ(calls, 1);
}

}  // namespace
}  // namespace radsearch::rl
