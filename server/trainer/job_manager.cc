#include "server/trainer/job_manager.h"

#include <google/protobuf/util/json_util.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "common/status_macros.h"
#include "models/nn/binary_io.h"
#include "models/rl/double_dqn_trainer.h"
#include "models/store/model_store.h"
#include "server/common/log_text.h"
#include "server/common/proto_convert.h"

namespace radsearch::trainer {
namespace fs = std::filesystem;

namespace {

constexpr char kJobFile[] = "job.json";
// job.json renamed so when the job's end could not be journaled: job.json.failed, ...
constexpr v1::JobState kEnds[] = {v1::JOB_STATE_SUCCEEDED, v1::JOB_STATE_FAILED,
                                  v1::JOB_STATE_CANCELLED};
std::string EndMarker(v1::JobState end) {
  return absl::StrCat(kJobFile, ".", server::JobStateName(end));
}

}  // namespace

std::string JobManager::JobDir(const std::string& job_id) const {
  return options_.jobs_dir + "/" + job_id;
}

absl::StatusOr<std::unique_ptr<JobManager>> JobManager::Create(Options options) {
  RADSEARCH_RETURN_IF_ERROR(PrepareFolders(&options));
  std::unique_ptr<JobManager> m(new JobManager(std::move(options)));
  if (absl::Status s = m->Recover(); !s.ok()) return s;
  m->worker_ = std::thread([raw = m.get()] { raw->WorkerLoop(); });
  return m;
}

absl::Status JobManager::Recover() {
  std::vector<std::string> ids;
  std::error_code ec;
  for (const auto& d : fs::directory_iterator(options_.jobs_dir, ec)) {
    if (!d.is_directory()) continue;
    bool journaled = fs::exists(d.path() / kJobFile);
    for (v1::JobState end : kEnds) journaled = journaled || fs::exists(d.path() / EndMarker(end));
    if (journaled) ids.push_back(d.path().filename());
  }
  std::sort(ids.begin(), ids.end());
  std::lock_guard<std::mutex> lock(mu_);
  for (const std::string& id : ids) {
    // An end that could not be journaled outranks what the journal last said.
    std::optional<v1::JobState> unjournaled_end;
    std::string file = JobDir(id) + "/" + kJobFile;
    for (v1::JobState end : kEnds) {
      if (fs::exists(JobDir(id) + "/" + EndMarker(end))) {
        unjournaled_end = end;
        file = JobDir(id) + "/" + EndMarker(end);
      }
    }
    absl::StatusOr<std::string> text = nn::ReadFile(file);
    Entry e;
    if (!text.ok() || !google::protobuf::util::JsonStringToMessage(*text, &e.job).ok()) {
      spdlog::error("job journal: {} is unreadable; left alone", file);
      continue;
    }
    if (unjournaled_end) {
      e.end_marked = true;
      e.job.set_state(*unjournaled_end);
      e.job.set_message(absl::StrCat(
          server::JobStateName(*unjournaled_end),
          " while its record could not be written (a full disk?); what it said then is in the "
          "trainer's log of that time"));
      spdlog::warn("job {}: {}", id, e.job.message());
    }
    int n = 0;
    if (std::sscanf(id.c_str(), "job-%d", &n) == 1) next_id_ = std::max(next_id_, n + 1);
    if (e.job.state() == v1::JOB_STATE_RUNNING) {
      if (FoundPublished(options_.store_dir, &e.job)) {
      } else {
        // The checkpoint says where the job resumes: progress reports may have gone further.
        absl::StatusOr<std::int64_t> at =
            rl::FineTuneCheckpointEpisode(JobDir(id) + "/" + kTrainDir);
        e.resume = at.ok();
        e.job.set_state(v1::JOB_STATE_QUEUED);
        e.job.set_episodes_done(at.ok() ? *at : 0);
        e.job.set_message(e.resume ? absl::StrCat("resuming from the checkpoint at episode ", *at,
                                                  " after a restart")
                                   : "starting over after a restart (no checkpoint yet)");
        spdlog::info("job {}: interrupted by a stop; {}", id, e.job.message());
      }
    }
    if (e.job.state() == v1::JOB_STATE_QUEUED) queue_.push_back(id);
    auto [it, inserted] = jobs_.emplace(id, std::move(e));
    Changed(it->second);
  }
  PruneEndedJobs();
  if (!jobs_.empty()) {
    spdlog::info("job journal: {} jobs, {} queued", jobs_.size(), queue_.size());
  }
  return absl::OkStatus();
}

JobManager::~JobManager() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  work_.notify_all();
  changed_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void JobManager::Changed(Entry& e) {
  ++e.revision;
  std::string json;
  google::protobuf::util::JsonPrintOptions po;
  po.add_whitespace = true;
  const std::string dir = JobDir(e.job.job_id());
  if (google::protobuf::util::MessageToJsonString(e.job, &json, po).ok()) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (absl::Status s = options_.write_file(dir + "/" + kJobFile, json); !s.ok()) {
      spdlog::error("job {}: cannot journal: {}", e.job.job_id(), s.ToString());
      if (server::JobEnded(e.job.state())) {
        // The end must survive a restart, or the job would run again: a rename needs no
        // space where a write does.
        const std::string marker = dir + "/" + EndMarker(e.job.state());
        if (::rename((dir + "/" + kJobFile).c_str(), marker.c_str()) != 0) {
          spdlog::critical("job {}: cannot mark its end ({}) either: {}", e.job.job_id(),
                           server::JobStateName(e.job.state()), std::strerror(errno));
        }
      }
    } else if (e.end_marked) {
      for (v1::JobState end : kEnds) fs::remove(dir + "/" + EndMarker(end), ec);
      e.end_marked = false;
    }
  }
  changed_.notify_all();
}

const JobManager::Entry* JobManager::Visible(const std::string& job_id,
                                             const server::Identity& who) const {
  auto it = jobs_.find(job_id);
  if (it == jobs_.end() || !VisibleTo(it->second.job, who)) return nullptr;
  return &it->second;
}

absl::StatusOr<v1::Job> JobManager::Submit(const v1::FineTuneRequest& request,
                                           const server::Identity& who) {
  absl::StatusOr<v1::FineTuneRequest> r = CheckedRequest(request, options_);
  if (!r.ok()) return r.status();

  std::lock_guard<std::mutex> lock(mu_);
  if (static_cast<int>(queue_.size()) >= options_.max_queued) {
    return absl::ResourceExhaustedError(
        absl::StrCat(queue_.size(), " jobs are queued already (the maximum)"));
  }
  int active = 0;
  for (const auto& [id, e] : jobs_) {
    if (e.job.owner() == who.name && !server::JobEnded(e.job.state())) ++active;
  }
  if (active >= options_.max_jobs_per_identity) {
    return absl::ResourceExhaustedError(
        absl::StrCat("'", who.name, "' has ", active,
                     " jobs queued or running, the most one identity may "
                     "(--max-jobs-per-identity); wait for one to end or cancel one"));
  }
  const std::string id = absl::StrFormat("job-%06d", next_id_++);
  Entry e;
  e.job = NewJob(id, *r, who);
  auto [it, inserted] = jobs_.emplace(id, std::move(e));
  Changed(it->second);
  queue_.push_back(id);
  work_.notify_all();
  return it->second.job;
}

absl::StatusOr<v1::Job> JobManager::Get(const std::string& job_id,
                                        const server::Identity& who) const {
  std::lock_guard<std::mutex> lock(mu_);
  const Entry* e = Visible(job_id, who);
  if (e == nullptr) return NoJob(job_id);
  return e->job;
}

absl::StatusOr<std::vector<v1::Job>> JobManager::List(const server::Identity& who, int page_size,
                                                      const std::string& page_token,
                                                      std::string* next_page_token) const {
  RADSEARCH_ASSIGN_OR_RETURN(page_size, PageSize(page_size));
  const std::string after = page_token;  // next_page_token may be the same string.
  next_page_token->clear();
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<v1::Job> out;
  size_t bytes = 0;
  // The token is the last id of the previous page: ids sort in the order jobs came.
  for (auto it = after.empty() ? jobs_.begin() : jobs_.upper_bound(after); it != jobs_.end();
       ++it) {
    if (Visible(it->first, who) == nullptr) continue;
    const size_t size = it->second.job.ByteSizeLong();
    if (static_cast<int>(out.size()) == page_size ||
        (!out.empty() && bytes + size > kMaxPageBytes)) {
      *next_page_token = out.back().job_id();
      break;
    }
    out.push_back(it->second.job);
    bytes += size;
  }
  return out;
}

std::map<v1::JobState, int> JobManager::CountByState() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::map<v1::JobState, int> counts;
  for (const auto& [id, e] : jobs_) ++counts[e.job.state()];
  return counts;
}

void JobManager::PruneEndedJobs() {
  int ended = 0;
  for (const auto& [id, e] : jobs_) ended += server::JobEnded(e.job.state()) ? 1 : 0;
  for (auto it = jobs_.begin(); it != jobs_.end() && ended > options_.keep_ended_jobs;) {
    if (!server::JobEnded(it->second.job.state())) {
      ++it;
      continue;
    }
    std::error_code ec;
    fs::remove_all(JobDir(it->first), ec);
    if (ec) spdlog::warn("job {}: cannot remove its record: {}", it->first, ec.message());
    it = jobs_.erase(it);
    --ended;
  }
  changed_.notify_all();  // Watchers of a pruned job find it gone.
}

absl::StatusOr<v1::Job> JobManager::Cancel(const std::string& job_id, const server::Identity& who) {
  std::lock_guard<std::mutex> lock(mu_);
  if (Visible(job_id, who) == nullptr) return NoJob(job_id);
  Entry& e = jobs_.at(job_id);
  if (server::JobEnded(e.job.state())) return AlreadyEnded(e.job);
  e.cancel = true;
  if (e.job.state() == v1::JOB_STATE_QUEUED) {
    queue_.erase(std::remove(queue_.begin(), queue_.end(), job_id), queue_.end());
    e.job.set_state(v1::JOB_STATE_CANCELLED);
    e.job.set_message("cancelled before it started");
    Changed(e);
  }
  spdlog::info("job {}: cancel requested by '{}'", job_id, server::LogSafe(who.name));
  return e.job;
}

absl::StatusOr<v1::Job> JobManager::WaitForChange(const std::string& job_id,
                                                  const server::Identity& who,
                                                  std::int64_t seen_revision,
                                                  std::chrono::milliseconds timeout,
                                                  std::int64_t* revision) const {
  std::unique_lock<std::mutex> lock(mu_);
  if (Visible(job_id, who) == nullptr) return NoJob(job_id);
  // Looked up again at every wake: an ended job's record may be pruned meanwhile.
  changed_.wait_for(lock, timeout, [&] {
    auto it = jobs_.find(job_id);
    return it == jobs_.end() || it->second.revision != seen_revision || stopping_;
  });
  const Entry* e = Visible(job_id, who);
  if (e == nullptr) return NoJob(job_id);
  *revision = e->revision;
  return e->job;
}

void JobManager::WorkerLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    work_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    const std::string id = queue_.front();
    queue_.pop_front();
    lock.unlock();
    Run(id);
    lock.lock();
  }
}

void JobManager::Run(const std::string& id) {
  rl::FineTuneOptions fo;
  {
    std::lock_guard<std::mutex> lock(mu_);
    Entry& e = jobs_.at(id);
    fo = TrainingOptions(e.job, options_, JobDir(id) + "/" + kTrainDir, e.resume);
    e.job.set_state(v1::JOB_STATE_RUNNING);
    Changed(e);
  }
  spdlog::info("job {} running{}", id, fo.resume ? " (resumed from its checkpoint)" : "");
  fo.progress = [this, &id](const rl::TrainProgress& p) {
    std::lock_guard<std::mutex> lock(mu_);
    Entry& e = jobs_.at(id);
    episodes_trained_ += std::max<std::int64_t>(0, p.episode - e.job.episodes_done());
    RecordProgress(p, &e.job);
    Changed(e);
  };
  fo.should_stop = [this, &id] {
    std::lock_guard<std::mutex> lock(mu_);
    return stopping_ || jobs_.at(id).cancel;
  };
  std::error_code ec;
  fs::create_directories(fo.work_dir, ec);
  absl::StatusOr<rl::FineTuneResult> result = rl::FineTune(fo);

  std::lock_guard<std::mutex> lock(mu_);
  Entry& e = jobs_.at(id);
  RecordEnd(
      result, e.cancel, [this](std::string_view m) { return WithoutServerPaths(m, options_); },
      &e.job);
  Changed(e);
  if (result.ok()) PruneTunedVersions(options_, *result);
  PruneEndedJobs();
}

}  // namespace radsearch::trainer
