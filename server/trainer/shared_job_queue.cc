#include "server/trainer/shared_job_queue.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status_macros.h"
#include "models/rl/double_dqn_trainer.h"
#include "server/common/log_text.h"
#include "server/common/proto_convert.h"

namespace radsearch::trainer {
namespace fs = std::filesystem;

namespace {

constexpr char kGroup[] = "trainers";

// Reserves a place for a new job of ARGV[1] within the quotas: -1 when ARGV[2] jobs are
// queued or running, -2 - n when the owner has n of its ARGV[3] already; else its number.
const server::RedisScript& AdmitScript() {
  static const auto* s = new server::RedisScript(R"lua(
if redis.call('HLEN', KEYS[2]) >= tonumber(ARGV[2]) then return -1 end
local n = 0
for _, owner in ipairs(redis.call('HVALS', KEYS[2])) do
  if owner == ARGV[1] then n = n + 1 end
end
if n >= tonumber(ARGV[3]) then return -2 - n end
local id = redis.call('INCR', KEYS[1])
redis.call('HSET', KEYS[2], string.format('job-%06d', id), ARGV[1])
return id
)lua");
  return *s;
}

// Files job ARGV[1] (number ARGV[2], record ARGV[3]) and queues it.
const server::RedisScript& CreateScript() {
  static const auto* s = new server::RedisScript(R"lua(
redis.call('HSET', KEYS[1], 'job', ARGV[3], 'rev', 1)
redis.call('ZADD', KEYS[2], ARGV[2], ARGV[1])
redis.call('HINCRBY', KEYS[3], 'JOB_STATE_QUEUED', 1)
redis.call('XADD', KEYS[4], 'MAXLEN', '~', 100000, '*', 'job', ARGV[1])
return 1
)lua");
  return *s;
}

// Writes the job's record ARGV[2] if its revision is still ARGV[1]; moves its count from state
// ARGV[3] to ARGV[4]; where ARGV[5] is not empty the job has ended: it leaves the active jobs
// and joins the ended ones with number ARGV[5]. -1 on a conflict, else the new revision.
const server::RedisScript& UpdateScript() {
  static const auto* s = new server::RedisScript(R"lua(
if redis.call('HGET', KEYS[1], 'rev') ~= ARGV[1] then return -1 end
redis.call('HSET', KEYS[1], 'job', ARGV[2])
if ARGV[3] ~= ARGV[4] then
  redis.call('HINCRBY', KEYS[2], ARGV[3], -1)
  redis.call('HINCRBY', KEYS[2], ARGV[4], 1)
end
if ARGV[5] ~= '' then
  redis.call('HDEL', KEYS[3], ARGV[6])
  redis.call('ZADD', KEYS[4], ARGV[5], ARGV[6])
end
return redis.call('HINCRBY', KEYS[1], 'rev', 1)
)lua");
  return *s;
}

// Renews consumer ARGV[2]'s claim on entry ARGV[3] if it still holds it: 1, else 0.
const server::RedisScript& RenewScript() {
  static const auto* s = new server::RedisScript(R"lua(
local p = redis.call('XPENDING', KEYS[1], ARGV[1], ARGV[3], ARGV[3], 1)
if #p == 0 or p[1][2] ~= ARGV[2] then return 0 end
redis.call('XCLAIM', KEYS[1], ARGV[1], ARGV[2], 0, ARGV[3], 'JUSTID')
return 1
)lua");
  return *s;
}

// Ids and records of the jobs numbered above ARGV[1], ARGV[2] at most.
const server::RedisScript& PageScript() {
  static const auto* s = new server::RedisScript(R"lua(
local ids = redis.call('ZRANGEBYSCORE', KEYS[1], '(' .. ARGV[1], '+inf', 'LIMIT', 0, ARGV[2])
local out = {}
for _, id in ipairs(ids) do
  out[#out + 1] = id
  out[#out + 1] = redis.call('HGET', ARGV[3] .. 'job:{' .. id .. '}', 'job') or ''
end
return out
)lua");
  return *s;
}

absl::StatusOr<std::int64_t> JobNumber(const std::string& id) {
  long long n = 0;
  char rest = 0;
  if (std::sscanf(id.c_str(), "job-%lld%c", &n, &rest) != 1 || n <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("'", id, "' is not a job id"));
  }
  return n;
}

std::string DefaultWorkerName() {
  char host[256] = {0};
  gethostname(host, sizeof(host) - 1);
  return absl::StrCat(host, "-", getpid());
}

}  // namespace

absl::StatusOr<std::unique_ptr<SharedJobQueue>> SharedJobQueue::Create(server::RedisClient* redis,
                                                                       Options options) {
  RADSEARCH_RETURN_IF_ERROR(PrepareFolders(&options.jobs));
  if (options.worker_name.empty()) options.worker_name = DefaultWorkerName();
  if (!(options.lease_seconds >= 1.0)) {
    return absl::InvalidArgumentError("the job lease must be at least 1 second");
  }
  std::unique_ptr<SharedJobQueue> q(new SharedJobQueue(redis, std::move(options)));
  absl::StatusOr<server::RedisReply> group =
      redis->Command({"XGROUP", "CREATE", q->Key("jobs:queue"), kGroup, "0", "MKSTREAM"});
  if (!group.ok() && group.status().message().find("BUSYGROUP") == absl::string_view::npos) {
    return group.status();
  }
  q->worker_ = std::thread([raw = q.get()] { raw->WorkerLoop(); });
  spdlog::info("trainer worker {} on the shared job queue {}jobs:queue (lease {:.0f} s)",
               q->options_.worker_name, q->options_.key_prefix, q->options_.lease_seconds);
  return q;
}

SharedJobQueue::~SharedJobQueue() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  stop_.notify_all();
  if (worker_.joinable()) worker_.join();
}

std::string SharedJobQueue::JobKey(const std::string& id) const {
  return absl::StrCat(options_.key_prefix, "job:{", id, "}");
}

std::string SharedJobQueue::WithoutServerPaths(std::string_view message) const {
  return trainer::WithoutServerPaths(message, options_.jobs);
}

absl::StatusOr<std::optional<SharedJobQueue::Record>> SharedJobQueue::Load(
    const std::string& id) const {
  absl::StatusOr<server::RedisReply> r =
      redis_->Command({"HMGET", JobKey(id), "job", "rev", "cancel"});
  if (!r.ok()) return r.status();
  if (r->elements.size() != 3 || r->elements[0].nil()) return std::optional<Record>();
  Record record;
  if (!record.job.ParseFromString(r->elements[0].str)) {
    return absl::InternalError(absl::StrCat("the record of job ", id, " is unreadable"));
  }
  record.rev = std::atoll(r->elements[1].str.c_str());
  record.cancel = r->elements[2].str == "1";
  return std::optional<Record>(std::move(record));
}

absl::StatusOr<v1::Job> SharedJobQueue::Update(
    const std::string& id, const std::function<bool(const Record&, v1::Job*)>& change) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    RADSEARCH_ASSIGN_OR_RETURN(std::optional<Record> record, Load(id));
    if (!record) return NoJob(id);
    v1::Job job = record->job;
    if (!change(*record, &job)) return job;
    const bool ended = server::JobEnded(job.state()) && !server::JobEnded(record->job.state());
    absl::StatusOr<std::int64_t> number = JobNumber(id);
    if (!number.ok()) return number.status();
    absl::StatusOr<server::RedisReply> r = redis_->Eval(
        UpdateScript(), {JobKey(id), Key("jobs:states"), Key("jobs:active"), Key("jobs:ended")},
        {std::to_string(record->rev), job.SerializeAsString(),
         v1::JobState_Name(record->job.state()), v1::JobState_Name(job.state()),
         ended ? std::to_string(*number) : "", id});
    if (!r.ok()) return r.status();
    if (r->integer >= 0) {
      if (ended) PruneEndedJobs();
      return job;
    }
  }
  return absl::AbortedError(absl::StrCat("job ", id, " kept changing; try again"));
}

absl::StatusOr<v1::Job> SharedJobQueue::Submit(const v1::FineTuneRequest& request,
                                               const server::Identity& who) {
  RADSEARCH_ASSIGN_OR_RETURN(const v1::FineTuneRequest r, CheckedRequest(request, options_.jobs));
  absl::StatusOr<server::RedisReply> admitted =
      redis_->Eval(AdmitScript(), {Key("jobs:seq"), Key("jobs:active")},
                   {who.name, std::to_string(options_.jobs.max_queued),
                    std::to_string(options_.jobs.max_jobs_per_identity)});
  if (!admitted.ok()) return admitted.status();
  if (admitted->integer == -1) {
    return absl::ResourceExhaustedError(absl::StrCat(
        options_.jobs.max_queued, " jobs are queued or running already (the maximum)"));
  }
  if (admitted->integer < -1) {
    return absl::ResourceExhaustedError(
        absl::StrCat("'", who.name, "' has ", -2 - admitted->integer,
                     " jobs queued or running, the most one identity may "
                     "(--max-jobs-per-identity); wait for one to end or cancel one"));
  }
  const std::string id = absl::StrFormat("job-%06d", admitted->integer);
  v1::Job job = NewJob(id, r, who);
  absl::StatusOr<server::RedisReply> created =
      redis_->Eval(CreateScript(), {JobKey(id), Key("jobs"), Key("jobs:states"), Key("jobs:queue")},
                   {id, std::to_string(admitted->integer), job.SerializeAsString()});
  if (!created.ok()) {
    redis_->Command({"HDEL", Key("jobs:active"), id}).IgnoreError();
    return created.status();
  }
  return job;
}

absl::StatusOr<v1::Job> SharedJobQueue::Get(const std::string& job_id,
                                            const server::Identity& who) const {
  RADSEARCH_ASSIGN_OR_RETURN(std::optional<Record> record, Load(job_id));
  if (!record || !VisibleTo(record->job, who)) return NoJob(job_id);
  return record->job;
}

absl::StatusOr<std::vector<v1::Job>> SharedJobQueue::List(const server::Identity& who,
                                                          int page_size,
                                                          const std::string& page_token,
                                                          std::string* next_page_token) const {
  RADSEARCH_ASSIGN_OR_RETURN(page_size, PageSize(page_size));
  std::int64_t after = 0;
  if (!page_token.empty()) {
    absl::StatusOr<std::int64_t> n = JobNumber(page_token);
    if (!n.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("bad page_token '", page_token, "'"));
    }
    after = *n;
  }
  next_page_token->clear();
  std::vector<v1::Job> out;
  size_t bytes = 0;
  while (true) {
    absl::StatusOr<server::RedisReply> r =
        redis_->Eval(PageScript(), {Key("jobs")},
                     {std::to_string(after), std::to_string(kMaxPageSize), options_.key_prefix});
    if (!r.ok()) return r.status();
    if (r->elements.empty()) return out;
    for (size_t i = 0; i + 1 < r->elements.size(); i += 2) {
      const std::string& id = r->elements[i].str;
      after = JobNumber(id).value_or(after);
      v1::Job job;
      if (!job.ParseFromString(r->elements[i + 1].str) || !VisibleTo(job, who)) continue;
      const size_t size = job.ByteSizeLong();
      if (static_cast<int>(out.size()) == page_size ||
          (!out.empty() && bytes + size > kMaxPageBytes)) {
        *next_page_token = out.back().job_id();
        return out;
      }
      out.push_back(std::move(job));
      bytes += size;
    }
  }
}

absl::StatusOr<v1::Job> SharedJobQueue::Cancel(const std::string& job_id,
                                               const server::Identity& who) {
  RADSEARCH_ASSIGN_OR_RETURN(v1::Job job, Get(job_id, who));
  if (server::JobEnded(job.state())) return AlreadyEnded(job);
  RADSEARCH_RETURN_IF_ERROR(redis_->Command({"HSET", JobKey(job_id), "cancel", "1"}).status());
  RADSEARCH_ASSIGN_OR_RETURN(job, Update(job_id, [](const Record&, v1::Job* j) {
                               if (j->state() != v1::JOB_STATE_QUEUED) return false;
                               j->set_state(v1::JOB_STATE_CANCELLED);
                               j->set_message("cancelled before it started");
                               return true;
                             }));
  spdlog::info("job {}: cancel requested by '{}'", job_id, server::LogSafe(who.name));
  return job;
}

absl::StatusOr<v1::Job> SharedJobQueue::WaitForChange(const std::string& job_id,
                                                      const server::Identity& who,
                                                      std::int64_t seen_revision,
                                                      std::chrono::milliseconds timeout,
                                                      std::int64_t* revision) const {
  const auto end = std::chrono::steady_clock::now() + timeout;
  const auto poll = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.watch_poll_seconds));
  while (true) {
    RADSEARCH_ASSIGN_OR_RETURN(std::optional<Record> record, Load(job_id));
    if (!record || !VisibleTo(record->job, who)) return NoJob(job_id);
    // Between changes only the revision is read, not the job with its layouts.
    std::int64_t rev = record->rev;
    while (rev == seen_revision && !stopping_) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= end) break;
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(poll, end - now));
      absl::StatusOr<server::RedisReply> r = redis_->Command({"HGET", JobKey(job_id), "rev"});
      if (!r.ok()) return r.status();
      if (r->nil()) return NoJob(job_id);
      rev = std::atoll(r->str.c_str());
    }
    if (rev == record->rev) {
      *revision = record->rev;
      return record->job;
    }
    seen_revision = -1;  // Changed: read it whole, whatever its revision now.
  }
}

std::map<v1::JobState, int> SharedJobQueue::CountByState() const {
  std::map<v1::JobState, int> counts;
  absl::StatusOr<server::RedisReply> r = redis_->Command({"HGETALL", Key("jobs:states")});
  if (!r.ok()) return counts;
  for (size_t i = 0; i + 1 < r->elements.size(); i += 2) {
    v1::JobState state;
    if (v1::JobState_Parse(r->elements[i].str, &state)) {
      counts[state] = std::atoi(r->elements[i + 1].str.c_str());
    }
  }
  return counts;
}

void SharedJobQueue::PruneEndedJobs() {
  absl::StatusOr<server::RedisReply> n = redis_->Command({"ZCARD", Key("jobs:ended")});
  if (!n.ok() || n->integer <= options_.jobs.keep_ended_jobs) return;
  absl::StatusOr<server::RedisReply> oldest =
      redis_->Command({"ZRANGE", Key("jobs:ended"), "0",
                       std::to_string(n->integer - options_.jobs.keep_ended_jobs - 1)});
  if (!oldest.ok()) return;
  for (const server::RedisReply& e : oldest->elements) {
    const std::string& id = e.str;
    absl::StatusOr<std::optional<Record>> record = Load(id);
    // ZREM decides which worker removes it, when two prune at once.
    absl::StatusOr<server::RedisReply> removed = redis_->Command({"ZREM", Key("jobs:ended"), id});
    if (!removed.ok() || removed->integer != 1) continue;
    redis_->Command({"ZREM", Key("jobs"), id}).IgnoreError();
    redis_->Command({"DEL", JobKey(id), JobKey(id) + ":publish"}).IgnoreError();
    if (record.ok() && record->has_value()) {
      redis_
          ->Command(
              {"HINCRBY", Key("jobs:states"), v1::JobState_Name((*record)->job.state()), "-1"})
          .IgnoreError();
    }
    std::error_code ec;
    fs::remove_all(options_.jobs.jobs_dir + "/" + id, ec);
  }
}

void SharedJobQueue::Ack(const std::string& entry) {
  absl::StatusOr<server::RedisReply> r =
      redis_->Command({"XACK", Key("jobs:queue"), kGroup, entry});
  if (!r.ok())
    spdlog::warn("job queue: cannot acknowledge entry {}: {}", entry, r.status().ToString());
}

void SharedJobQueue::WorkerLoop() {
  const std::string lease_ms = std::to_string(std::llround(options_.lease_seconds * 1000));
  const std::string& me = options_.worker_name;
  while (!stopping_) {
    // First a job whose worker stopped renewing its claim, then a new one.
    bool taken_over = true;
    absl::StatusOr<server::RedisReply> r = redis_->Command(
        {"XAUTOCLAIM", Key("jobs:queue"), kGroup, me, lease_ms, "0-0", "COUNT", "1"});
    const server::RedisReply* entries =
        r.ok() && r->elements.size() >= 2 ? &r->elements[1] : nullptr;
    if (entries == nullptr || entries->elements.empty()) {
      taken_over = false;
      r = redis_->Command({"XREADGROUP", "GROUP", kGroup, me, "COUNT", "1", "BLOCK", "1000",
                           "STREAMS", Key("jobs:queue"), ">"});
      // [[stream, [[entry, [field, value]]]]]
      entries = r.ok() && !r->nil() && !r->elements.empty() && r->elements[0].elements.size() == 2
                    ? &r->elements[0].elements[1]
                    : nullptr;
    }
    if (!r.ok()) {
      spdlog::warn("job queue: {}; trying again", r.status().ToString());
      std::unique_lock<std::mutex> lock(mu_);
      stop_.wait_for(lock, std::chrono::seconds(1), [this] { return stopping_.load(); });
      continue;
    }
    if (entries == nullptr || entries->elements.empty()) continue;
    const server::RedisReply& entry = entries->elements[0];
    if (entry.elements.size() != 2 || entry.elements[1].elements.size() != 2) {
      if (!entry.elements.empty()) Ack(entry.elements[0].str);  // Deleted or not a job.
      continue;
    }
    Run(entry.elements[0].str, entry.elements[1].elements[1].str, taken_over);
  }
}

void SharedJobQueue::Run(const std::string& entry, const std::string& id, bool taken_over) {
  const std::string& me = options_.worker_name;
  const std::string work_dir = options_.jobs.jobs_dir + "/" + id + "/" + kTrainDir;
  absl::StatusOr<std::int64_t> at = rl::FineTuneCheckpointEpisode(work_dir);
  bool run = false;
  absl::StatusOr<v1::Job> started = Update(id, [&](const Record& record, v1::Job* job) {
    run = false;
    if (server::JobEnded(job->state())) return false;
    if (record.cancel) {
      job->set_state(v1::JOB_STATE_CANCELLED);
      job->set_message(absl::StrCat("cancelled at episode ", job->episodes_done()));
      return true;
    }
    if (FoundPublished(options_.jobs.store_dir, job)) return true;  // Its worker went after.
    run = true;
    job->set_state(v1::JOB_STATE_RUNNING);
    job->set_message(taken_over ? absl::StrCat("taken over by ", me,
                                               " from a worker that stopped renewing its "
                                               "claim; ",
                                               at.ok() ? absl::StrCat("resuming at episode ", *at)
                                                       : std::string("starting over"))
                                : absl::StrCat("running on ", me));
    return true;
  });
  if (!started.ok()) {
    if (absl::IsNotFound(started.status())) Ack(entry);  // Pruned meanwhile.
    spdlog::warn("job {}: cannot start: {}", id, started.status().ToString());
    return;
  }
  if (!run) {
    Ack(entry);
    return;
  }
  if (taken_over) {
    ++taken_over_;
    spdlog::info("job {} taken over: {}", id, started->message());
  } else {
    spdlog::info("job {} running on {}{}", id, me, at.ok() ? " (resumed from its checkpoint)" : "");
  }

  // The claim, renewed while the job runs; `lost` once another worker holds it.
  std::atomic<bool> lost{false};
  std::atomic<bool> done{false};
  std::mutex renew_mu;
  std::condition_variable renew_cv;
  // A claim that could not be renewed for a lease may be another worker's by now: this one
  // stops, so that two workers never train one job for long.
  std::thread renew([&] {
    const auto every = std::chrono::duration<double>(options_.lease_seconds / 4);
    const auto lease = std::chrono::duration<double>(options_.lease_seconds);
    auto renewed = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(renew_mu);
    while (!renew_cv.wait_for(lock, every, [&] { return done.load(); })) {
      absl::StatusOr<server::RedisReply> r =
          redis_->Eval(RenewScript(), {Key("jobs:queue")}, {kGroup, me, entry});
      if ((r.ok() && r->integer == 0) ||
          (!r.ok() && std::chrono::steady_clock::now() - renewed > lease)) {
        lost = true;
        return;
      }
      if (r.ok()) renewed = std::chrono::steady_clock::now();
    }
  });
  std::atomic<bool> cancel{false};
  auto last_check = std::chrono::steady_clock::now();
  rl::FineTuneOptions fo = TrainingOptions(*started, options_.jobs, work_dir, at.ok());
  fo.progress = [&](const rl::TrainProgress& p) {
    absl::StatusOr<v1::Job> updated = Update(id, [&](const Record& record, v1::Job* job) {
      cancel = cancel || record.cancel;
      if (lost || server::JobEnded(job->state())) return false;
      episodes_trained_ += std::max<std::int64_t>(0, p.episode - job->episodes_done());
      RecordProgress(p, job);
      return true;
    });
    if (!updated.ok())
      spdlog::warn("job {}: progress not recorded: {}", id, updated.status().ToString());
  };
  fo.should_stop = [&] {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_check > std::chrono::milliseconds(500)) {
      last_check = now;
      absl::StatusOr<server::RedisReply> c = redis_->Command({"HGET", JobKey(id), "cancel"});
      if (c.ok() && c->str == "1") cancel = true;
    }
    return stopping_ || lost || cancel;
  };
  fo.claim_publish = [&]() -> absl::Status {
    absl::StatusOr<server::RedisReply> r =
        redis_->Command({"SET", JobKey(id) + ":publish", me, "NX", "PX", "600000", "GET"});
    if (!r.ok()) return r.status();
    if (r->nil() || r->str == me) return absl::OkStatus();
    lost = true;
    return absl::AbortedError(absl::StrCat("worker ", r->str, " publishes this job"));
  };
  std::error_code ec;
  fs::create_directories(work_dir, ec);
  absl::StatusOr<rl::FineTuneResult> result = rl::FineTune(fo);
  {
    std::lock_guard<std::mutex> lock(renew_mu);
    done = true;
  }
  renew_cv.notify_all();
  renew.join();

  if (lost) {
    spdlog::warn("job {}: another worker holds it now; this one leaves it", id);
    return;
  }
  bool requeue = false;
  absl::StatusOr<v1::Job> ended = Update(id, [&](const Record& record, v1::Job* job) {
    const bool cancelled = cancel || record.cancel;
    requeue = !RecordEnd(
        result, cancelled, [this](std::string_view m) { return WithoutServerPaths(m); }, job);
    if (requeue) {
      job->set_state(v1::JOB_STATE_QUEUED);
      job->set_message(absl::StrCat("handed back to the queue at episode ", job->episodes_done(),
                                    " by a stopping worker; resumes from its checkpoint"));
    }
    return true;
  });
  if (!ended.ok()) {
    // Left claimed: another worker takes it over once the claim lapses.
    spdlog::error("job {}: its end could not be recorded: {}", id, ended.status().ToString());
    return;
  }
  if (requeue) {
    redis_->Command({"XADD", Key("jobs:queue"), "*", "job", id}).IgnoreError();
  } else if (result.ok()) {
    PruneTunedVersions(options_.jobs, *result);
  }
  Ack(entry);
}

}  // namespace radsearch::trainer
