// A fixed set of threads that run one indexed task each, in lock step with the caller.
#ifndef RADSEARCH_MODELS_RL_WORKER_POOL_H_
#define RADSEARCH_MODELS_RL_WORKER_POOL_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace radsearch::rl {

// Run(fn) calls fn(0) on the calling thread and fn(1..n-1) on the pool's threads, and
// returns when all are done. Run is not reentrant; one caller at a time.
//
// Gradient steps take a few hundred microseconds, and a futex wake-up between virtual
// CPUs can take a large part of that, so idle workers first spin for a while (about a
// millisecond) on the task counter before they sleep; the caller spins for completion.
class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return static_cast<int>(threads_.size()) + 1; }
  void Run(const std::function<void(int)>& fn);

 private:
  void Loop(int index);

  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable start_cv_;
  const std::function<void(int)>* task_ = nullptr;
  std::atomic<long> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace radsearch::rl

#endif  // RADSEARCH_MODELS_RL_WORKER_POOL_H_
