// Paces the retries of calls a server cut off (a restart, a network drop).
#ifndef RADSEARCH_CLIENT_RETRY_PACER_H_
#define RADSEARCH_CLIENT_RETRY_PACER_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "absl/status/status.h"

namespace radsearch::client {

// What a server that restarts or drops off the network answers: UNAVAILABLE (it cannot be
// reached) or CANCELLED (it shut down with the call in flight).
inline bool ServerCutOff(const absl::Status& s) {
  return absl::IsUnavailable(s) || absl::IsCancelled(s);
}

// Waits 0.1 s before the first retry, twice as long before each further one, at most 2 s, and
// gives up `seconds` after it was made or last Reset(). While the channel is not connected, a
// wait resets the channel's connection backoff and ends as soon as the channel connects. Left
// to itself, gRPC waits 1 s after a refused connection and 1.6 times longer after each further
// one, up to 2 min, and a call made meanwhile fails at once: a planner back after 0.15 s went
// unused for 5 s. Not thread-safe.
class RetryPacer {
 public:
  using Clock = std::chrono::steady_clock;
  struct Options {
    double seconds = 30.0;  // How long to keep trying after the last news; 0: never retry.
    double first_wait_seconds = 0.1;
    double max_wait_seconds = 2.0;
    // Injected for tests: the time, and the wait.
    std::function<Clock::time_point()> now = Clock::now;
    std::function<void(std::chrono::duration<double>)> sleep = [](std::chrono::duration<double> d) {
      std::this_thread::sleep_for(d);
    };
  };
  // `channel` (may be null) is the one whose connection backoff each retry resets.
  RetryPacer(std::shared_ptr<grpc::Channel> channel, Options options);

  // Waits before the next try (less, once the channel connects) and returns true, or returns
  // false at once when the wait would end past the deadline.
  bool WaitForNextTry();
  // News of progress: the deadline starts again and the waits from the first.
  void Reset();

 private:
  std::shared_ptr<grpc::Channel> channel_;
  Options options_;
  Clock::time_point deadline_;
  double wait_ = 0;
};

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_RETRY_PACER_H_
