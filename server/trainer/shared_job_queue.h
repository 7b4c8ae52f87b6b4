// The fine-tune jobs of trainer workers that share one Redis and one model store (a
// ReadWriteMany volume): any worker answers any call, and each runs one job at a time.
//
// Jobs wait in a Redis stream read by one consumer group; a worker that takes a job renews
// its claim every lease / 4. A job whose claim has not been renewed for a lease (its worker
// was killed, or lost Redis) is taken over by the next worker that looks for work and resumes
// from its checkpoint in the shared store (<jobs>/<id>/train); a worker that finds its claim
// taken, or cannot renew it for a lease, stops the job without recording anything. Publishing is
// claimed in Redis, once per job, and a job whose version is in the store already publishes no
// other (rl::FineTuneOptions::claim_publish). A worker stopped cleanly checkpoints its job and
// hands it back to the queue.
//
// Keys, under the prefix P ("radsearch:"): P jobs:seq (the last job number), P jobs (every
// job by number), P jobs:ended (ended jobs by number), P jobs:active (queued and running jobs:
// id -> owner), P jobs:states (jobs by state), P jobs:queue (the stream; group "trainers"),
// P job:{ID} (hash: job = radsearch.v1.Job, rev, cancel), P job:{ID}:publish (who publishes).
#ifndef RADSEARCH_SERVER_TRAINER_SHARED_JOB_QUEUE_H_
#define RADSEARCH_SERVER_TRAINER_SHARED_JOB_QUEUE_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "server/common/redis_client.h"
#include "server/trainer/fine_tune_job.h"
#include "server/trainer/jobs.h"

namespace radsearch::trainer {

class SharedJobQueue final : public Jobs {
 public:
  struct Options {
    JobOptions jobs;  // jobs_dir must be on the store every worker shares.
    std::string key_prefix = "radsearch:";
    // A running job's worker renews its claim every lease / 4; a claim not renewed for a
    // lease is taken over (within a lease and a second of the worker's end).
    double lease_seconds = 10.0;
    std::string worker_name;  // Empty: <host>-<pid>.
    // WatchJob reads a job this often while it waits for a change.
    double watch_poll_seconds = 0.2;
  };

  // `redis` must outlive the queue. Creates the consumer group when it is not there, removes
  // what interrupted publishes left in the store (older than a minute) and starts the worker.
  static absl::StatusOr<std::unique_ptr<SharedJobQueue>> Create(server::RedisClient* redis,
                                                                Options options);
  // Stops the running job at its next episode with a checkpoint and hands it back to the
  // queue, where another worker (or this one, started again) resumes it.
  ~SharedJobQueue() override;

  // Jobs. Answers from Redis: UNAVAILABLE when it cannot be reached. max_queued bounds the
  // queued and running jobs of all workers together.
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

  // Jobs this worker took over from a worker whose claim had lapsed.
  std::int64_t taken_over() const { return taken_over_.load(); }
  const std::string& worker_name() const { return options_.worker_name; }

 private:
  // A job as Redis holds it.
  struct Record {
    v1::Job job;
    std::int64_t rev = 0;
    bool cancel = false;
  };
  SharedJobQueue(server::RedisClient* redis, Options options)
      : redis_(redis), options_(std::move(options)) {}
  std::string JobKey(const std::string& id) const;
  std::string Key(const std::string& name) const { return options_.key_prefix + name; }
  absl::StatusOr<std::optional<Record>> Load(const std::string& id) const;
  // Applies `change` to the job and writes it if nobody wrote it meanwhile (else reads it
  // again and retries); `change` returns false to write nothing. The job as written (or
  // left) comes back.
  absl::StatusOr<v1::Job> Update(const std::string& id,
                                 const std::function<bool(const Record&, v1::Job*)>& change);
  void WorkerLoop();
  // Runs the job of stream entry `entry`; `taken_over` when its claim had lapsed.
  void Run(const std::string& entry, const std::string& id, bool taken_over);
  // Acknowledges the stream entry: no worker takes it again.
  void Ack(const std::string& entry);
  void PruneEndedJobs();
  std::string WithoutServerPaths(std::string_view message) const;

  server::RedisClient* redis_;
  Options options_;
  std::atomic<bool> stopping_{false};
  std::atomic<std::int64_t> episodes_trained_{0};
  std::atomic<std::int64_t> taken_over_{0};
  std::mutex mu_;
  std::condition_variable stop_;
  std::thread worker_;
};

}  // namespace radsearch::trainer

#endif  // RADSEARCH_SERVER_TRAINER_SHARED_JOB_QUEUE_H_
