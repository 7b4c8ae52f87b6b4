// A bounded pool of threads for work that must not hold up the rest: a planner runs its
// heavy decisions (a bayes move on a large area takes milliseconds) here, so that
// they queue behind each other and not in front of the cheap ones that gRPC's own threads
// answer at once.
#ifndef RADSEARCH_SERVER_COMMON_WORK_POOL_H_
#define RADSEARCH_SERVER_COMMON_WORK_POOL_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace radsearch::server {

class WorkPool {
 public:
  // `threads` >= 1 run the work, in the order it came; at most `max_queued` wait.
  WorkPool(int threads, int max_queued);
  // Runs what is queued, then joins the threads.
  ~WorkPool();

  // Queues `work`; false (and nothing queued) when max_queued are waiting already.
  bool TrySubmit(std::function<void()> work);

  int threads() const { return static_cast<int>(threads_.size()); }
  int max_queued() const { return max_queued_; }

  // Thread-safe.

 private:
  void Loop();
  const int max_queued_;
  std::mutex mu_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

// Half the CPUs this process may run on, at least 1: the default size of a planner's pool
// for heavy decisions, which leaves the rest to the cheap ones.
int HalfTheCpus();

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_WORK_POOL_H_
