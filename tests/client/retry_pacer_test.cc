#include "client/retry_pacer.h"

#include <gtest/gtest.h>

#include "client/call.h"

namespace radsearch::client {
namespace {

// A pacer on a fake clock that the waits advance; `waits` records them in seconds.
class RetryPacerTest : public ::testing::Test {
 protected:
  RetryPacer::Options FakeClock(double seconds) {
    RetryPacer::Options o;
    o.seconds = seconds;
    o.now = [this] { return now_; };
    o.sleep = [this](std::chrono::duration<double> d) {
      waits_.push_back(d.count());
      now_ += std::chrono::duration_cast<RetryPacer::Clock::duration>(d);
    };
    return o;
  }
  RetryPacer::Clock::time_point now_{};
  std::vector<double> waits_;
};

TEST_F(RetryPacerTest, WaitsDoubleUpToTheCapUntilTheDeadline) {
  RetryPacer pacer(nullptr, FakeClock(10.0));
  int tries = 0;
  while (pacer.WaitForNextTry()) ++tries;
  // 0.1 + 0.2 + 0.4 + 0.8 + 1.6 + 2 + 2 + 2 = 9.1 s; another 2 s would end past 10 s.
  const std::vector<double> want = {0.1, 0.2, 0.4, 0.8, 1.6, 2.0, 2.0, 2.0};
  ASSERT_EQ(waits_.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_DOUBLE_EQ(waits_[i], want[i]) << i;
  EXPECT_EQ(tries, 8);
}

TEST_F(RetryPacerTest, ProgressStartsTheDeadlineAndTheWaitsAgain) {
  RetryPacer pacer(nullptr, FakeClock(1.0));
  ASSERT_TRUE(pacer.WaitForNextTry());   // 0.1
  ASSERT_TRUE(pacer.WaitForNextTry());   // 0.2
  ASSERT_TRUE(pacer.WaitForNextTry());   // 0.4: 0.7 s gone
  EXPECT_FALSE(pacer.WaitForNextTry());  // 0.8 would end at 1.5 s.
  pacer.Reset();
  EXPECT_TRUE(pacer.WaitForNextTry());
  EXPECT_DOUBLE_EQ(waits_.back(), 0.1);
}

TEST_F(RetryPacerTest, ZeroSecondsNeverRetries) {
  RetryPacer pacer(nullptr, FakeClock(0.0));
  EXPECT_FALSE(pacer.WaitForNextTry());
  EXPECT_TRUE(waits_.empty());
}

TEST_F(RetryPacerTest, ResetsAChannelsBackoffWithoutHarm) {
  RetryPacer pacer(MakeChannel("127.0.0.1:1"), FakeClock(1.0));
  EXPECT_TRUE(pacer.WaitForNextTry());
}

TEST(ServerCutOffTest, OnlyUnavailableAndCancelled) {
  EXPECT_TRUE(ServerCutOff(absl::UnavailableError("down")));
  EXPECT_TRUE(ServerCutOff(absl::CancelledError("shutting down")));
  EXPECT_FALSE(ServerCutOff(absl::NotFoundError("no such job")));
  EXPECT_FALSE(ServerCutOff(absl::OkStatus()));
}

}  // namespace
}  // namespace radsearch::client
