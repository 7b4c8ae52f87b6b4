// How many lines a flood of like events may log: a burst at once, then a steady rate.
#ifndef RADSEARCH_SERVER_COMMON_LOG_BUDGET_H_
#define RADSEARCH_SERVER_COMMON_LOG_BUDGET_H_

#include <cstdint>
#include <functional>
#include <mutex>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace radsearch::server {

// A token bucket of log lines. Each event takes a line if one is left; lines come back at
// `lines_per_second`, up to `burst`. An event that finds none is counted, and the next event
// that gets a line is told how many went unlogged before it, so the log still says how many
// there were. Thread-safe.
class LogBudget {
 public:
  struct Options {
    int burst = 100;                // Lines that may be logged at once after a quiet spell.
    double lines_per_second = 1.0;  // Lines that come back each second, up to `burst`.
    std::function<absl::Time()> now = [] { return absl::Now(); };  // The clock (tests).
  };

  explicit LogBudget(Options options);

  // Whether this event may be logged. When it may, `*unlogged` (when given) is set to the
  // number of events since the last logged one that were not.
  bool Take(int64_t* unlogged = nullptr);

  // The number of events not logged since the last logged one, which the caller reports
  // itself; the next event logged is not told of them again. Takes no line.
  int64_t TakeUnlogged();

  // A full burst again, and nothing unlogged (for tests that count lines).
  void Refill();

 private:
  const Options options_;
  std::mutex mu_;
  double lines_;  // Lines left, fractional between refills.
  absl::Time last_;
  int64_t unlogged_ = 0;
};

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_LOG_BUDGET_H_
