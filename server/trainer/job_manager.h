// Fine-tune jobs of one trainer: a queue run one at a time, journaled in the model store so
// that a trainer killed at any moment restarts with no job lost. Knows nothing of gRPC beyond
// the proto messages it journals. (Trainer workers that share one queue: SharedJobQueue.)
#ifndef RADSEARCH_SERVER_TRAINER_JOB_MANAGER_H_
#define RADSEARCH_SERVER_TRAINER_JOB_MANAGER_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "server/trainer/fine_tune_job.h"
#include "server/trainer/jobs.h"

namespace radsearch::trainer {

class JobManager final : public Jobs {
 public:
  using Options = JobOptions;

  // Removes what interrupted publishes left in the store, and reads the journal: queued jobs
  // are queued again; a job that was running resumes from its last checkpoint (or starts
  // over when it had none), or is marked succeeded when it had already published; a job
  // whose end could not be journaled (a full disk) keeps that end. Then starts the worker.
  //
  // A job's end is journaled before anyone is told of it. Where job.json cannot be written,
  // it is renamed job.json.<state> ("failed", "cancelled", "succeeded"), which needs no
  // space, so that a restart does not run an ended job again.
  static absl::StatusOr<std::unique_ptr<JobManager>> Create(Options options);
  // Stops the running job at its next episode with a checkpoint; it stays "running" in
  // the journal and resumes when a trainer starts on the same store again.
  ~JobManager() override;

  // Jobs. Cancel stops a running job at its next episode.
  absl::StatusOr<v1::Job> Submit(const v1::FineTuneRequest& request,
                                 const server::Identity& who) override;
  absl::StatusOr<v1::Job> Get(const std::string& job_id,
                              const server::Identity& who) const override;
  using Jobs::List;
  absl::StatusOr<std::vector<v1::Job>> List(const server::Identity& who, int page_size,
                                            const std::string& page_token,
                                            std::string* next_page_token) const override;
  absl::StatusOr<v1::Job> Cancel(const std::string& job_id, const server::Identity& who) override;
  absl::StatusOr<v1::Job> WaitForChange(const std::string& job_id, const server::Identity& who,
                                        std::int64_t seen_revision,
                                        std::chrono::milliseconds timeout,
                                        std::int64_t* revision) const override;
  std::map<v1::JobState, int> CountByState() const override;
  std::int64_t episodes_trained() const override { return episodes_trained_.load(); }

  // Thread-safe.

 private:
  struct Entry {
    v1::Job job;
    std::int64_t revision = 0;
    bool cancel = false;
    bool resume = false;      // Continue from the checkpoint in its training folder.
    bool end_marked = false;  // Its end is in a job.json.<state>, until job.json says it.
  };

  explicit JobManager(Options options) : options_(std::move(options)) {}
  // The entry of `job_id` when `who` may see it, else null; requires mu_.
  const Entry* Visible(const std::string& job_id, const server::Identity& who) const;
  absl::Status Recover();
  void WorkerLoop();
  void Run(const std::string& job_id);
  // Removes the records of the oldest ended jobs past keep_ended_jobs; requires mu_.
  void PruneEndedJobs();
  // Journals entry's job and wakes watchers; requires mu_.
  void Changed(Entry& entry);
  std::string JobDir(const std::string& job_id) const;

  Options options_;
  mutable std::mutex mu_;
  mutable std::condition_variable changed_;
  std::condition_variable work_;
  std::map<std::string, Entry> jobs_;
  std::deque<std::string> queue_;
  int next_id_ = 1;
  bool stopping_ = false;
  std::atomic<std::int64_t> episodes_trained_{0};
  std::thread worker_;
};

}  // namespace radsearch::trainer

#endif  // RADSEARCH_SERVER_TRAINER_JOB_MANAGER_H_
