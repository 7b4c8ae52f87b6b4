// Fine-tune jobs: a queue run one at a time, journaled in the model store so that a
// trainer killed at any moment restarts with no job lost. Knows nothing of gRPC beyond
// the proto messages it journals.
#ifndef RADSEARCH_SERVER_TRAINER_JOB_MANAGER_H_
#define RADSEARCH_SERVER_TRAINER_JOB_MANAGER_H_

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
#include "models/nn/binary_io.h"
#include "models/policy/policy_registry.h"
#include "models/rl/fine_tune.h"
#include "radsearch/v1/radsearch.pb.h"
#include "server/common/identity.h"

namespace radsearch::trainer {

class JobManager {
 public:
  struct Options {
    std::string store_dir;  // Base models come from here; results are published here.
    std::string jobs_dir;   // Journal and training files; empty = <store_dir>/.jobs.
    std::string default_model = kDefaultModelName;  // Base when a request names none.
    // Quotas; past them, RESOURCE_EXHAUSTED (or INVALID_ARGUMENT for a job too large).
    int max_queued = 64;                 // Queued jobs at most, of everyone.
    int max_jobs_per_identity = 4;       // Queued and running jobs of one identity.
    std::int64_t max_episodes = 200000;  // Episodes of one job (about 50 min here).
    int max_layouts = 64;                // Layouts of one job.
    int keep_ended_jobs = 1000;          // Records of ended jobs kept; older ones go.
    int keep_tagged_versions = 16;       // Per model: fine-tuned versions kept.
    int threads = 2;                     // Learner threads of a running job.
    rl::TrainConfig recipe = rl::FineTuneRecipe();
    int eval_searches = 100;        // Per layout, base vs tuned.
    double progress_seconds = 1.0;  // How often a running job's progress is updated.
    // Writes a journal file atomically (tests give one that fails, as a full disk would).
    std::function<absl::Status(const std::string& path, std::string_view bytes)> write_file =
        nn::WriteFileAtomic;
  };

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
  ~JobManager();

  // Validates and queues a job owned by `who`; the version it publishes records `who` as
  // its publisher. INVALID_ARGUMENT (layouts, episodes, names), NOT_FOUND (base model or
  // version), RESOURCE_EXHAUSTED (queue full).
  absl::StatusOr<v1::Job> Submit(const v1::FineTuneRequest& request, const server::Identity& who);
  // A job is seen only by its owner and by admins: to anyone else it is NOT_FOUND, as an
  // unknown id is.
  absl::StatusOr<v1::Job> Get(const std::string& job_id, const server::Identity& who) const;
  // The jobs `who` may see, oldest first: `page_size` of them at most (and about 1 MiB),
  // from `page_token` (empty: the first); `*next_page_token` empty on the last page.
  // INVALID_ARGUMENT for a bad token or size.
  absl::StatusOr<std::vector<v1::Job>> List(const server::Identity& who, int page_size,
                                            const std::string& page_token,
                                            std::string* next_page_token) const;
  // Every job `who` may see (tests, tools).
  std::vector<v1::Job> List(const server::Identity& who) const;
  // A queued job is cancelled at once, a running one at its next episode (it then reads
  // JOB_STATE_CANCELLED). FAILED_PRECONDITION for a job that has already ended.
  absl::StatusOr<v1::Job> Cancel(const std::string& job_id, const server::Identity& who);

  // The job once its revision differs from `seen_revision` (at once when it does), or
  // when `timeout` passes; `*revision` gets the revision returned.
  absl::StatusOr<v1::Job> WaitForChange(const std::string& job_id, const server::Identity& who,
                                        std::int64_t seen_revision,
                                        std::chrono::milliseconds timeout,
                                        std::int64_t* revision) const;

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
  // `message` with the journal's and the store's folders written <jobs> and <store>.
  std::string WithoutServerPaths(std::string_view message) const;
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
  std::thread worker_;
};

}  // namespace radsearch::trainer

#endif  // RADSEARCH_SERVER_TRAINER_JOB_MANAGER_H_
