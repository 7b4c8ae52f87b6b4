#include "server/common/periodic_task.h"

#include <chrono>

namespace radsearch::server {

PeriodicTask::PeriodicTask(double period_seconds, std::function<void()> fn) {
  if (period_seconds <= 0.0) return;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(period_seconds));
  thread_ = std::thread([this, period, fn = std::move(fn)] {
    std::unique_lock<std::mutex> lock(mu_);
    while (!cv_.wait_for(lock, period, [this] { return stopping_; })) {
      lock.unlock();
      fn();
      lock.lock();
    }
  });
}

PeriodicTask::~PeriodicTask() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

}  // namespace radsearch::server
