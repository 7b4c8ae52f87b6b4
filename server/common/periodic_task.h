// A function run on its own thread at a fixed period until the task is destroyed.
#ifndef RADSEARCH_SERVER_COMMON_PERIODIC_TASK_H_
#define RADSEARCH_SERVER_COMMON_PERIODIC_TASK_H_

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace radsearch::server {

// Calls `fn` every `period_seconds` (first after one period) on a thread of its own. The
// destructor wakes the thread, waits for a running call to finish and joins: after it, `fn`
// is never called again. A period <= 0 starts no thread.
class PeriodicTask {
 public:
  PeriodicTask(double period_seconds, std::function<void()> fn);
  ~PeriodicTask();
  PeriodicTask(const PeriodicTask&) = delete;
  PeriodicTask& operator=(const PeriodicTask&) = delete;

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_PERIODIC_TASK_H_
