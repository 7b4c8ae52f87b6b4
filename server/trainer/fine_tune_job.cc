#include "server/trainer/fine_tune_job.h"

#include <spdlog/spdlog.h>

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "models/store/model_store.h"
#include "server/common/log_text.h"
#include "server/common/proto_convert.h"

namespace radsearch::trainer {
namespace fs = std::filesystem;

namespace {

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

}  // namespace

absl::StatusOr<v1::FineTuneRequest> CheckedRequest(const v1::FineTuneRequest& request,
                                                   const JobOptions& options) {
  if (request.layouts_size() > options.max_layouts) {
    return absl::InvalidArgumentError(absl::StrCat("a job takes at most ", options.max_layouts,
                                                   " layouts (this trainer's --max-layouts), got ",
                                                   request.layouts_size()));
  }
  absl::StatusOr<std::vector<Area>> layouts = Layouts(request);
  if (!layouts.ok()) return layouts.status();
  const std::int64_t max_episodes = std::min(options.max_episodes, rl::kMaxFineTuneEpisodes);
  if (request.episodes() < 0 || request.episodes() > max_episodes) {
    return absl::InvalidArgumentError(absl::StrCat(
        "episodes must be in 1..", max_episodes,
        " (this trainer's --max-episodes; 0 = ", kDefaultEpisodes, ", or ", kDefaultWindowEpisodes,
        " searches for a detector-window base), got ", request.episodes()));
  }
  if (request.base_version() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("base_version must be >= 0 (0 = the newest), got ", request.base_version()));
  }
  v1::FineTuneRequest r = request;
  if (r.base_model().empty()) r.set_base_model(options.default_model);
  rl::FineTuneOptions fo;
  fo.store_dir = options.store_dir;
  fo.base_model = r.base_model();
  fo.base_version = r.base_version();
  fo.layouts = *layouts;
  if (r.episodes() == 0) {
    absl::StatusOr<nn::InputView> view = rl::BaseView(fo);
    if (!view.ok()) return view.status();
    r.set_episodes(*view == nn::InputView::kDetectorWindow ? kDefaultWindowEpisodes
                                                           : kDefaultEpisodes);
  }
  fo.episodes = r.episodes();
  fo.output_model = r.output_model();
  if (absl::Status s = rl::ValidateFineTune(fo); !s.ok()) return s;
  return r;
}

v1::Job NewJob(const std::string& job_id, const v1::FineTuneRequest& checked,
               const server::Identity& who) {
  v1::Job job;
  job.set_job_id(job_id);
  job.set_state(v1::JOB_STATE_QUEUED);
  *job.mutable_request() = checked;
  job.set_episodes_total(checked.episodes());
  job.set_created(NowIso8601());
  job.set_owner(who.name);
  job.set_owner_role(server::RoleName(who.role));
  spdlog::info(
      "job {} queued for '{}' ({}): fine-tune {}/{} on {} layout(s), {} episodes", job_id,
      server::LogSafe(who.name), server::RoleName(who.role), checked.base_model(),
      checked.base_version() == 0 ? std::string("newest") : std::to_string(checked.base_version()),
      checked.layouts_size(), checked.episodes());
  return job;
}

bool VisibleTo(const v1::Job& job, const server::Identity& who) {
  return who.role == server::Role::kAdmin || job.owner() == who.name;
}

absl::Status NoJob(const std::string& job_id) {
  return absl::NotFoundError(absl::StrCat("no job '", job_id, "'"));
}

absl::Status AlreadyEnded(const v1::Job& job) {
  return absl::FailedPreconditionError(absl::StrCat("job ", job.job_id(), " has already ended (",
                                                    server::JobStateName(job.state()), ")"));
}

absl::StatusOr<int> PageSize(int page_size) {
  if (page_size < 0 || page_size > kMaxPageSize) {
    return absl::InvalidArgumentError(absl::StrCat("page_size must be in 0..", kMaxPageSize,
                                                   " (0 = ", kDefaultPageSize, "), got ",
                                                   page_size));
  }
  return page_size == 0 ? kDefaultPageSize : page_size;
}

rl::FineTuneOptions TrainingOptions(const v1::Job& job, const JobOptions& options,
                                    const std::string& work_dir, bool resume) {
  const v1::FineTuneRequest& r = job.request();
  rl::FineTuneOptions fo;
  fo.store_dir = options.store_dir;
  fo.base_model = r.base_model();
  fo.base_version = r.base_version();
  // Checked at Submit; a journal that lost them leaves none, which FineTune refuses.
  if (absl::StatusOr<std::vector<Area>> layouts = Layouts(r); layouts.ok()) fo.layouts = *layouts;
  fo.episodes = r.episodes();
  fo.seed = r.seed();
  fo.output_model = r.output_model();
  fo.work_dir = work_dir;
  fo.resume = resume;
  fo.job_id = job.job_id();
  fo.published_by = job.owner();
  fo.publisher_role = job.owner_role();
  fo.recipe = options.recipe;
  fo.window_recipe = options.window_recipe;
  fo.threads = options.threads;
  fo.eval_searches = options.eval_searches;
  return fo;
}

void RecordProgress(const rl::TrainProgress& p, v1::Job* job) {
  job->set_episodes_done(p.episode);
  job->set_episodes_total(p.total_episodes);
  job->set_eta_seconds(p.eta_seconds);
  job->set_elapsed_seconds(p.wall_seconds);
  job->set_epsilon(p.epsilon);
  job->set_loss(p.loss);
  if (p.eval) job->set_mean_reward(p.eval->mean_reward);
}

bool RecordEnd(const absl::StatusOr<rl::FineTuneResult>& result, bool cancel_requested,
               const std::function<std::string(std::string_view)>& scrub, v1::Job* job) {
  const std::string& id = job->job_id();
  if (result.ok()) {
    job->set_state(v1::JOB_STATE_SUCCEEDED);
    job->set_result_model(result->published.name);
    job->set_result_version(result->published.version);
    job->set_evaluation_json(result->evaluation.dump());
    job->set_message(absl::StrCat("published ", result->published.name, "/",
                                  result->published.version, " after ",
                                  absl::StrFormat("%.0f", result->training_seconds), " s"));
    spdlog::info("job {} succeeded: {}", id, job->message());
  } else if (absl::IsCancelled(result.status()) && !cancel_requested) {
    // The trainer is stopping: the job stays running and resumes later.
    job->set_message(absl::StrCat("interrupted at episode ", job->episodes_done(),
                                  " by a trainer stop; resumes on restart"));
    spdlog::info("job {}: {}", id, job->message());
    return false;
  } else if (absl::IsCancelled(result.status())) {
    job->set_state(v1::JOB_STATE_CANCELLED);
    job->set_message(absl::StrCat("cancelled at episode ", job->episodes_done()));
    spdlog::info("job {} cancelled", id);
  } else {
    job->set_state(v1::JOB_STATE_FAILED);
    // Clients read the failure without the server's folders; the log keeps them.
    const std::string failure(result.status().message());
    job->set_message(scrub(failure));
    spdlog::error("job {} failed: {}", id, server::LogSafe(failure));
  }
  return true;
}

void PruneTunedVersions(const JobOptions& options, const rl::FineTuneResult& result) {
  const int pruned = ModelStore(options.store_dir)
                         .PruneTaggedVersions(result.published.name, options.keep_tagged_versions);
  if (pruned > 0) {
    spdlog::info("model {}: removed its {} oldest fine-tuned version(s), keeping the newest {}",
                 result.published.name, pruned, options.keep_tagged_versions);
  }
}

std::string WithoutServerPaths(std::string_view message, const JobOptions& options) {
  std::string out(message);
  // The journal first: by default it lies inside the store.
  for (const auto& [dir, name] :
       {std::pair{options.jobs_dir, "<jobs>"}, std::pair{options.store_dir, "<store>"}}) {
    if (dir.empty()) continue;
    out = absl::StrReplaceAll(out, {{dir, name}});
    std::error_code ec;
    const std::string absolute = fs::absolute(dir, ec).lexically_normal().string();
    if (!ec && absolute != dir) out = absl::StrReplaceAll(out, {{absolute, name}});
  }
  return out;
}

absl::Status PrepareFolders(JobOptions* options) {
  if (options->jobs_dir.empty()) options->jobs_dir = options->store_dir + "/.jobs";
  std::error_code ec;
  if (!fs::is_directory(options->store_dir, ec)) {
    return absl::NotFoundError(
        absl::StrCat("model store '", options->store_dir, "' is not a folder"));
  }
  fs::create_directories(options->jobs_dir, ec);
  if (ec) {
    return absl::PermissionDeniedError(
        absl::StrCat("cannot create the job journal '", options->jobs_dir, "': ", ec.message()));
  }
  if (const int removed = ModelStore(options->store_dir).RemoveUnfinishedPublishes(); removed > 0) {
    spdlog::info("model store: removed {} folder(s) left by publishes that never finished",
                 removed);
  }
  return absl::OkStatus();
}

bool FoundPublished(const std::string& store_dir, v1::Job* job) {
  std::optional<ModelVersion> v = rl::FindPublishedByJob(ModelStore(store_dir), job->job_id());
  if (!v) return false;
  job->set_state(v1::JOB_STATE_SUCCEEDED);
  job->set_result_model(v->name);
  job->set_result_version(v->version);
  job->set_message(
      absl::StrCat("published ", v->name, "/", v->version, " before its trainer stopped"));
  if (v->metadata.contains("evaluation"))
    job->set_evaluation_json(v->metadata["evaluation"].dump());
  return true;
}

}  // namespace radsearch::trainer
