// The fine-tune jobs a trainer answers for, whoever runs them: one trainer's own queue
// (JobManager) or the queue trainer workers share (SharedJobQueue). TrainerService serves
// either.
#ifndef RADSEARCH_SERVER_TRAINER_JOBS_H_
#define RADSEARCH_SERVER_TRAINER_JOBS_H_

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "radsearch/v1/radsearch.pb.h"
#include "server/common/identity.h"

namespace radsearch::trainer {

// Thread-safe.
class Jobs {
 public:
  virtual ~Jobs() = default;

  // Validates and queues a job owned by `who`; the version it publishes records `who` as
  // its publisher. INVALID_ARGUMENT (layouts, episodes, names), NOT_FOUND (base model or
  // version), RESOURCE_EXHAUSTED (queue full, or `who` has its most jobs).
  virtual absl::StatusOr<v1::Job> Submit(const v1::FineTuneRequest& request,
                                         const server::Identity& who) = 0;
  // A job is seen only by its owner and by admins: to anyone else it is NOT_FOUND, as an
  // unknown id is.
  virtual absl::StatusOr<v1::Job> Get(const std::string& job_id,
                                      const server::Identity& who) const = 0;
  // The jobs `who` may see, oldest first: `page_size` of them at most (and about 1 MiB),
  // from `page_token` (empty: the first); `*next_page_token` empty on the last page.
  // INVALID_ARGUMENT for a bad token or size.
  virtual absl::StatusOr<std::vector<v1::Job>> List(const server::Identity& who, int page_size,
                                                    const std::string& page_token,
                                                    std::string* next_page_token) const = 0;
  // Every job `who` may see (tests, tools).
  std::vector<v1::Job> List(const server::Identity& who) const;
  // A queued job is cancelled at once, a running one at its next progress report (it then
  // reads JOB_STATE_CANCELLED). FAILED_PRECONDITION for a job that has already ended.
  virtual absl::StatusOr<v1::Job> Cancel(const std::string& job_id,
                                         const server::Identity& who) = 0;
  // The job once its revision differs from `seen_revision` (at once when it does), or when
  // `timeout` passes; `*revision` gets the revision returned.
  virtual absl::StatusOr<v1::Job> WaitForChange(const std::string& job_id,
                                                const server::Identity& who,
                                                std::int64_t seen_revision,
                                                std::chrono::milliseconds timeout,
                                                std::int64_t* revision) const = 0;

  // For the metrics: the jobs known, by state, and the training episodes this process has
  // run since it started.
  virtual std::map<v1::JobState, int> CountByState() const = 0;
  virtual std::int64_t episodes_trained() const = 0;
};

}  // namespace radsearch::trainer

#endif  // RADSEARCH_SERVER_TRAINER_JOBS_H_
