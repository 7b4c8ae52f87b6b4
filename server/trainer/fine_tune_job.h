// What one fine-tune job is, whichever trainer runs it and wherever it is recorded (a
// trainer's own journal, or the queue that trainer workers share): the limits a request must
// keep, the job it makes, who may see it, the training it runs, and how its progress and its
// end are recorded.
#ifndef RADSEARCH_SERVER_TRAINER_FINE_TUNE_JOB_H_
#define RADSEARCH_SERVER_TRAINER_FINE_TUNE_JOB_H_

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "models/nn/binary_io.h"
#include "models/policy/policy_registry.h"
#include "models/rl/fine_tune.h"
#include "radsearch/v1/radsearch.pb.h"
#include "server/common/identity.h"

namespace radsearch::trainer {

inline constexpr std::int64_t kDefaultEpisodes = 6000;       // A request's 0 ...
inline constexpr std::int64_t kDefaultWindowEpisodes = 160;  // ... for a detector-window base.
inline constexpr int kDefaultPageSize = 100;                 // ListJobs' 0.
inline constexpr int kMaxPageSize = 1000;
inline constexpr size_t kMaxPageBytes = 1 << 20;  // A ListJobs page holds about this much.
inline constexpr char kTrainDir[] = "train";      // <jobs>/<id>/train: checkpoints and curves.

struct JobOptions {
  std::string store_dir;  // Base models come from here; results are published here.
  std::string jobs_dir;   // Journal and training files; empty = <store_dir>/.jobs.
  std::string default_model = kDefaultModelName;  // Base when a request names none.
  // Quotas; past them, RESOURCE_EXHAUSTED (or INVALID_ARGUMENT for a job too large).
  int max_queued = 64;                            // Queued jobs at most, of everyone.
  int max_jobs_per_identity = 4;                  // Queued and running jobs of one identity.
  std::int64_t max_episodes = 200000;             // Episodes of one job (about 50 min here).
  int max_layouts = 64;                           // Layouts of one job.
  int keep_ended_jobs = 1000;                     // Records of ended jobs kept; older ones go.
  int keep_tagged_versions = 16;                  // Per model: fine-tuned versions kept.
  int threads = 2;                                // Learner threads of a running job.
  rl::TrainConfig recipe = rl::FineTuneRecipe();  // Whole-area bases.
  rl::ImitationConfig window_recipe = rl::WindowFineTuneRecipe();  // Detector-window bases.
  int eval_searches = 100;                                         // Per layout, base vs tuned.
  double progress_seconds = 1.0;  // How often a running job's progress is updated.
  // Writes a journal file atomically (tests give one that fails, as a full disk would).
  std::function<absl::Status(const std::string& path, std::string_view bytes)> write_file =
      nn::WriteFileAtomic;
};

// `request` checked against `options` (INVALID_ARGUMENT: layouts, episodes, names; NOT_FOUND:
// base model or version), with its defaults filled in.
absl::StatusOr<v1::FineTuneRequest> CheckedRequest(const v1::FineTuneRequest& request,
                                                   const JobOptions& options);
// A queued job of `who` for a checked request.
v1::Job NewJob(const std::string& job_id, const v1::FineTuneRequest& checked,
               const server::Identity& who);
// A job is seen only by its owner and by admins: to anyone else it is NOT_FOUND (NoJob), as an
// unknown id is.
bool VisibleTo(const v1::Job& job, const server::Identity& who);
absl::Status NoJob(const std::string& job_id);
// FAILED_PRECONDITION for a Cancel of a job that has ended.
absl::Status AlreadyEnded(const v1::Job& job);
// ListJobs' page size, 0 made the default; INVALID_ARGUMENT outside 0..kMaxPageSize.
absl::StatusOr<int> PageSize(int page_size);

// The training of `job`, in `work_dir`, resumed from its checkpoint there or not.
rl::FineTuneOptions TrainingOptions(const v1::Job& job, const JobOptions& options,
                                    const std::string& work_dir, bool resume);
void RecordProgress(const rl::TrainProgress& p, v1::Job* job);
// Records how FineTune ended in `job`, as clients read it (`scrub` takes the server's folders
// out of a failure): succeeded, cancelled (`cancel_requested`), failed; or, for a training
// stopped by its trainer, still running, which is what this returns false for. Logs it.
bool RecordEnd(const absl::StatusOr<rl::FineTuneResult>& result, bool cancel_requested,
               const std::function<std::string(std::string_view)>& scrub, v1::Job* job);
// After a publish: the model's oldest fine-tuned versions past keep_tagged_versions go.
void PruneTunedVersions(const JobOptions& options, const rl::FineTuneResult& result);
// `message` with the journal's and the store's folders written <jobs> and <store>.
std::string WithoutServerPaths(std::string_view message, const JobOptions& options);
// Fills in jobs_dir's default, checks the store, creates the journal's folder, and removes what
// interrupted publishes left in the store (a minute old or more). NOT_FOUND for no store,
// PERMISSION_DENIED for a journal that cannot be made.
absl::Status PrepareFolders(JobOptions* options);
// `job`'s state in the store where a trainer stopped while running it: succeeded when the
// store holds what it published (true), else left alone (false).
bool FoundPublished(const std::string& store_dir, v1::Job* job);

}  // namespace radsearch::trainer

#endif  // RADSEARCH_SERVER_TRAINER_FINE_TUNE_JOB_H_
