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
constexpr char kTrainDir[] = "train";
constexpr std::int64_t kDefaultEpisodes = 6000;
constexpr int kDefaultPageSize = 100;
constexpr int kMaxPageSize = 1000;
constexpr size_t kMaxPageBytes = 1 << 20;

absl::StatusOr<std::vector<Area>> Layouts(const v1::FineTuneRequest& request) {
  if (request.layouts().empty()) {
    return absl::InvalidArgumentError("FineTuneRequest has no layouts");
  }
  std::vector<Area> areas;
  for (int i = 0; i < request.layouts_size(); ++i) {
    absl::StatusOr<Area> a = server::AreaFromProto(request.layouts(i));
    if (!a.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("layout ", i + 1, ": ", a.status().message()));
    }
    areas.push_back(*std::move(a));
  }
  return areas;
}

std::string EndMarker(v1::JobState end) {
  return absl::StrCat(kJobFile, ".", server::JobStateName(end));
}

absl::Status NoJob(const std::string& job_id) {
  return absl::NotFoundError(absl::StrCat("no job '", job_id, "'"));
}

}  // namespace

std::string JobManager::JobDir(const std::string& job_id) const {
  return options_.jobs_dir + "/" + job_id;
}

std::string JobManager::WithoutServerPaths(std::string_view message) const {
  std::string out(message);
  // The journal first: by default it lies inside the store.
  for (const auto& [dir, name] :
       {std::pair{options_.jobs_dir, "<jobs>"}, std::pair{options_.store_dir, "<store>"}}) {
    if (dir.empty()) continue;
    out = absl::StrReplaceAll(out, {{dir, name}});
    std::error_code ec;
    const std::string absolute = fs::absolute(dir, ec).lexically_normal().string();
    if (!ec && absolute != dir) out = absl::StrReplaceAll(out, {{absolute, name}});
  }
  return out;
}

absl::StatusOr<std::unique_ptr<JobManager>> JobManager::Create(Options options) {
  if (options.jobs_dir.empty()) options.jobs_dir = options.store_dir + "/.jobs";
  std::error_code ec;
  if (!fs::is_directory(options.store_dir, ec)) {
    return absl::NotFoundError(
        absl::StrCat("model store '", options.store_dir, "' is not a folder"));
  }
  fs::create_directories(options.jobs_dir, ec);
  if (ec) {
    return absl::PermissionDeniedError(
        absl::StrCat("cannot create the job journal '", options.jobs_dir, "': ", ec.message()));
  }
  if (const int removed = ModelStore(options.store_dir).RemoveUnfinishedPublishes(); removed > 0) {
    spdlog::info("model store: removed {} folder(s) left by publishes that never finished",
                 removed);
  }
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
  const ModelStore store(options_.store_dir);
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
      if (std::optional<ModelVersion> v = rl::FindPublishedByJob(store, id)) {
        e.job.set_state(v1::JOB_STATE_SUCCEEDED);
        e.job.set_result_model(v->name);
        e.job.set_result_version(v->version);
        e.job.set_message(
            absl::StrCat("published ", v->name, "/", v->version, " before the trainer stopped"));
        if (v->metadata.contains("evaluation")) {
          e.job.set_evaluation_json(v->metadata["evaluation"].dump());
        }
      } else {
        // The checkpoint says where the job resumes: progress reports may have gone further.
        absl::StatusOr<std::int64_t> at = rl::CheckpointEpisode(JobDir(id) + "/" + kTrainDir);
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
  if (it == jobs_.end()) return nullptr;
  if (who.role != server::Role::kAdmin && it->second.job.owner() != who.name) return nullptr;
  return &it->second;
}

absl::StatusOr<v1::Job> JobManager::Submit(const v1::FineTuneRequest& request,
                                           const server::Identity& who) {
  if (request.layouts_size() > options_.max_layouts) {
    return absl::InvalidArgumentError(absl::StrCat("a job takes at most ", options_.max_layouts,
                                                   " layouts (this trainer's --max-layouts), got ",
                                                   request.layouts_size()));
  }
  absl::StatusOr<std::vector<Area>> layouts = Layouts(request);
  if (!layouts.ok()) return layouts.status();
  const std::int64_t max_episodes = std::min(options_.max_episodes, rl::kMaxFineTuneEpisodes);
  if (request.episodes() < 0 || request.episodes() > max_episodes) {
    return absl::InvalidArgumentError(absl::StrCat(
        "episodes must be in 1..", max_episodes,
        " (this trainer's --max-episodes; 0 = ", kDefaultEpisodes, "), got ", request.episodes()));
  }
  if (request.base_version() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("base_version must be >= 0 (0 = the newest), got ", request.base_version()));
  }
  v1::FineTuneRequest r = request;
  if (r.base_model().empty()) r.set_base_model(options_.default_model);
  if (r.episodes() == 0) r.set_episodes(kDefaultEpisodes);
  rl::FineTuneOptions fo;
  fo.store_dir = options_.store_dir;
  fo.base_model = r.base_model();
  fo.base_version = r.base_version();
  fo.layouts = *layouts;
  fo.episodes = r.episodes();
  fo.output_model = r.output_model();
  if (absl::Status s = rl::ValidateFineTune(fo); !s.ok()) return s;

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
  e.job.set_job_id(id);
  e.job.set_state(v1::JOB_STATE_QUEUED);
  *e.job.mutable_request() = r;
  e.job.set_episodes_total(r.episodes());
  e.job.set_created(NowIso8601());
  e.job.set_owner(who.name);
  e.job.set_owner_role(server::RoleName(who.role));
  auto [it, inserted] = jobs_.emplace(id, std::move(e));
  Changed(it->second);
  queue_.push_back(id);
  work_.notify_all();
  spdlog::info("job {} queued for '{}' ({}): fine-tune {}/{} on {} layout(s), {} episodes", id,
               server::LogSafe(who.name), server::RoleName(who.role), r.base_model(),
               r.base_version() == 0 ? std::string("newest") : std::to_string(r.base_version()),
               r.layouts_size(), r.episodes());
  return it->second.job;
}

absl::StatusOr<v1::Job> JobManager::Get(const std::string& job_id,
                                        const server::Identity& who) const {
  std::lock_guard<std::mutex> lock(mu_);
  const Entry* e = Visible(job_id, who);
  if (e == nullptr) return NoJob(job_id);
  return e->job;
}

std::vector<v1::Job> JobManager::List(const server::Identity& who) const {
  std::vector<v1::Job> all;
  std::string token;
  do {
    absl::StatusOr<std::vector<v1::Job>> page = List(who, kMaxPageSize, token, &token);
    if (!page.ok()) break;
    for (v1::Job& j : *page) all.push_back(std::move(j));
  } while (!token.empty());
  return all;
}

absl::StatusOr<std::vector<v1::Job>> JobManager::List(const server::Identity& who, int page_size,
                                                      const std::string& page_token,
                                                      std::string* next_page_token) const {
  if (page_size < 0 || page_size > kMaxPageSize) {
    return absl::InvalidArgumentError(absl::StrCat("page_size must be in 0..", kMaxPageSize,
                                                   " (0 = ", kDefaultPageSize, "), got ",
                                                   page_size));
  }
  if (page_size == 0) page_size = kDefaultPageSize;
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
  if (server::JobEnded(e.job.state())) {
    return absl::FailedPreconditionError(absl::StrCat("job ", job_id, " has already ended (",
                                                      server::JobStateName(e.job.state()), ")"));
  }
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
    const v1::FineTuneRequest& r = e.job.request();
    fo.store_dir = options_.store_dir;
    fo.base_model = r.base_model();
    fo.base_version = r.base_version();
    fo.layouts = *Layouts(r);  // Checked at Submit.
    fo.episodes = r.episodes();
    fo.seed = r.seed();
    fo.output_model = r.output_model();
    fo.work_dir = JobDir(id) + "/" + kTrainDir;
    fo.resume = e.resume;
    fo.job_id = id;
    fo.published_by = e.job.owner();
    fo.publisher_role = e.job.owner_role();
    fo.recipe = options_.recipe;
    fo.threads = options_.threads;
    fo.eval_searches = options_.eval_searches;
    e.job.set_state(v1::JOB_STATE_RUNNING);
    Changed(e);
  }
  spdlog::info("job {} running{}", id, fo.resume ? " (resumed from its checkpoint)" : "");
  fo.progress = [this, &id](const rl::TrainProgress& p) {
    std::lock_guard<std::mutex> lock(mu_);
    Entry& e = jobs_.at(id);
    e.job.set_episodes_done(p.episode);
    e.job.set_episodes_total(p.total_episodes);
    e.job.set_eta_seconds(p.eta_seconds);
    e.job.set_elapsed_seconds(p.wall_seconds);
    e.job.set_epsilon(p.epsilon);
    e.job.set_loss(p.loss);
    if (p.eval) e.job.set_mean_reward(p.eval->mean_reward);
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
  if (result.ok()) {
    e.job.set_state(v1::JOB_STATE_SUCCEEDED);
    e.job.set_result_model(result->published.name);
    e.job.set_result_version(result->published.version);
    e.job.set_evaluation_json(result->evaluation.dump());
    e.job.set_message(absl::StrCat("published ", result->published.name, "/",
                                   result->published.version, " after ",
                                   absl::StrFormat("%.0f", result->training_seconds), " s"));
    spdlog::info("job {} succeeded: {}", id, e.job.message());
  } else if (absl::IsCancelled(result.status()) && !e.cancel) {
    // The trainer is stopping: the job stays running in the journal and resumes later.
    e.job.set_message(absl::StrCat("interrupted at episode ", e.job.episodes_done(),
                                   " by a trainer stop; resumes on restart"));
    spdlog::info("job {}: {}", id, e.job.message());
  } else if (absl::IsCancelled(result.status())) {
    e.job.set_state(v1::JOB_STATE_CANCELLED);
    e.job.set_message(absl::StrCat("cancelled at episode ", e.job.episodes_done()));
    spdlog::info("job {} cancelled", id);
  } else {
    e.job.set_state(v1::JOB_STATE_FAILED);
    // Clients read the failure without the server's folders; the log keeps them.
    const std::string failure(result.status().message());
    e.job.set_message(WithoutServerPaths(failure));
    spdlog::error("job {} failed: {}", id, server::LogSafe(failure));
  }
  Changed(e);
  if (result.ok()) {
    const int pruned =
        ModelStore(options_.store_dir)
            .PruneTaggedVersions(result->published.name, options_.keep_tagged_versions);
    if (pruned > 0) {
      spdlog::info("model {}: removed its {} oldest fine-tuned version(s), keeping the newest {}",
                   result->published.name, pruned, options_.keep_tagged_versions);
    }
  }
  PruneEndedJobs();
}

}  // namespace radsearch::trainer
