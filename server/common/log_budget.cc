#include "server/common/log_budget.h"

#include <algorithm>
#include <utility>

namespace radsearch::server {

LogBudget::LogBudget(Options options)
    : options_(std::move(options)), lines_(options_.burst), last_(options_.now()) {}

bool LogBudget::Take(int64_t* unlogged) {
  std::lock_guard<std::mutex> lock(mu_);
  const absl::Time now = options_.now();
  // A clock that steps back refills nothing.
  const double elapsed = std::max(0.0, absl::ToDoubleSeconds(now - last_));
  lines_ = std::min<double>(options_.burst, lines_ + elapsed * options_.lines_per_second);
  last_ = now;
  if (lines_ < 1.0) {
    ++unlogged_;
    return false;
  }
  lines_ -= 1.0;
  if (unlogged != nullptr) *unlogged = unlogged_;
  unlogged_ = 0;
  return true;
}

int64_t LogBudget::TakeUnlogged() {
  std::lock_guard<std::mutex> lock(mu_);
  return std::exchange(unlogged_, 0);
}

void LogBudget::Refill() {
  std::lock_guard<std::mutex> lock(mu_);
  lines_ = options_.burst;
  last_ = options_.now();
  unlogged_ = 0;
}

}  // namespace radsearch::server
