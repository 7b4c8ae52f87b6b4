// radsearch-trainer: fine-tunes models on submitted wall layouts and publishes them.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <optional>

#include "common/command_line.h"
#include "server/common/grpc_server.h"
#include "server/trainer/trainer_server.h"

namespace {

int Main(int argc, char** argv) {
  radsearch::server::BlockTerminationSignals();
  radsearch::trainer::TrainerOptions options;
  radsearch::server::ServerFlags server_flags;
  CLI::App app{
      "radsearch-trainer: the fine-tuning server (gRPC radsearch.v1.Trainer, plus "
      "grpc.health.v1 and server reflection). Runs submitted jobs one at a time: double DQN "
      "from a base model on the submitted layouts mixed with the base training distribution, "
      "then a base-vs-tuned evaluation, then an atomic publish of the next version into the "
      "store, tagged with the layouts. Jobs are journaled in <store>/.jobs: a trainer stopped "
      "or killed at any moment resumes its jobs when started again on the same store. With "
      "--redis, trainer workers on one store share one job queue instead."};
  radsearch::AddVersionFlag(app, "radsearch-trainer");
  radsearch::server::AddServerFlags(app, &options.listen, &options.tls, &options.auth_file,
                                    &server_flags);
  radsearch::server::AddMetricsFlag(app, &options.metrics_listen);
  radsearch::server::AddRedisFlags(
      app, &options.redis,
      "through which trainer workers on one model store share one job queue: each runs one job "
      "at a time, any answers any call, and a job whose worker dies is taken over from its "
      "checkpoint (docs/fleet.md). Default: this trainer's own queue, journaled in the store");
  app.add_option("--job-lease", options.lease_seconds,
                 "with --redis: seconds after which a running job whose worker stopped renewing "
                 "its claim is taken over by another worker")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3600.0));
  app.add_option("--worker-name", options.worker_name,
                 "with --redis: this worker's name in the queue and the jobs' messages; default: "
                 "<host>-<pid>");
  app.add_option("--store", options.jobs.store_dir,
                 "model store folder shared with the planner (required)")
      ->required();
  app.add_option("--default-model", options.jobs.default_model,
                 "base model for requests that name none")
      ->capture_default_str();
  app.add_option("--threads", options.jobs.threads, "learner threads of a running job")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--max-queued", options.jobs.max_queued, "queued jobs at most, of everyone")
      ->capture_default_str()
      ->check(radsearch::Positive());
  app.add_option("--max-jobs-per-identity", options.jobs.max_jobs_per_identity,
                 "queued and running jobs of one identity at most")
      ->capture_default_str()
      ->check(radsearch::Positive());
  app.add_option("--max-episodes", options.jobs.max_episodes, "episodes of one job at most")
      ->capture_default_str()
      ->check(CLI::Range(std::int64_t{1}, radsearch::rl::kMaxFineTuneEpisodes));
  app.add_option("--max-layouts", options.jobs.max_layouts, "layouts of one job at most")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--keep-ended-jobs", options.jobs.keep_ended_jobs,
                 "records of ended jobs kept (the oldest go first)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  app.add_option("--keep-tuned-versions", options.jobs.keep_tagged_versions,
                 "per model, fine-tuned (layout-tagged) versions kept after a publish; the "
                 "oldest go first, general versions never")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--eval-searches", options.jobs.eval_searches,
                 "searches per layout in a job's base-vs-tuned evaluation")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  std::string recipe;
  app.add_option("--recipe", recipe,
                 "fine-tuning recipe: a training config JSON (radsearch-train --config format) "
                 "without layouts; each request sets the layouts, episodes and seed; default: "
                 "the recipe of models/rl/configs/finetune-trap2.json")
      ->check(CLI::ExistingFile);
  std::string window_recipe;
  app.add_option("--window-recipe", window_recipe,
                 "fine-tuning recipe of detector-window bases (dqn-sites): an imitation config "
                 "JSON (radsearch-train --imitation --config format) without scenario layouts; "
                 "default: rl::WindowFineTuneRecipe (docs/navigator.md)")
      ->check(CLI::ExistingFile);
  if (std::optional<int> done = radsearch::ParseCommandLine(app, argc, argv, "radsearch-trainer")) {
    return *done;
  }

  if (!recipe.empty()) {
    absl::StatusOr<radsearch::rl::TrainConfig> config =
        radsearch::rl::FineTuneRecipeFromFile(recipe);
    if (!config.ok()) {
      spdlog::critical("--recipe: {}", config.status().ToString());
      return 2;
    }
    options.jobs.recipe = *config;
  }
  if (!window_recipe.empty()) {
    absl::StatusOr<radsearch::rl::ImitationConfig> config =
        radsearch::rl::WindowFineTuneRecipeFromFile(window_recipe);
    if (!config.ok()) {
      spdlog::critical("--window-recipe: {}", config.status().ToString());
      return 2;
    }
    options.jobs.window_recipe = *config;
  }
  using radsearch::trainer::TrainerServer;
  return radsearch::server::ServeUntilSignal<TrainerServer>(
      "trainer", server_flags, [&options] { return TrainerServer::Create(options); },
      [](TrainerServer&) {
        return std::string("stopping (a running job checkpoints and resumes on restart)");
      });
}

}  // namespace

// An exception that reaches here unwinds the server (a running job checkpoints) and exits 1
// with its message.
int main(int argc, char** argv) {
  return radsearch::RunToolMain("radsearch-trainer", Main, argc, argv);
}
