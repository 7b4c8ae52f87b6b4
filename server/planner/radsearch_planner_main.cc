// radsearch-planner: serves live searches with the trained models of a model store.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <optional>

#include "absl/strings/str_cat.h"
#include "common/command_line.h"
#include "server/common/grpc_server.h"
#include "server/planner/planner_server.h"

namespace {

int Main(int argc, char** argv) {
  radsearch::server::BlockTerminationSignals();
  radsearch::planner::PlannerOptions options;
  radsearch::server::ServerFlags server_flags;
  CLI::App app{
      "radsearch-planner: the search-planning server. Holds the trained models of a model "
      "store and steers live searches (gRPC radsearch.v1.SearchPlanner and ModelRegistry, "
      "plus grpc.health.v1 and server reflection). New model versions published into the "
      "store are picked up without a restart. Stops cleanly on SIGINT / SIGTERM."};
  radsearch::AddVersionFlag(app, "radsearch-planner");
  radsearch::server::AddServerFlags(app, &options.listen, &options.tls, &options.auth_file,
                                    &server_flags);
  radsearch::server::AddMetricsFlag(app, &options.metrics_listen);
  app.add_option("--store", options.store_dir,
                 "model store folder (<store>/<model>/<version>/); default: the shipped one");
  app.add_option("--default-model", options.default_model,
                 "model for sessions that name none and match no fine-tuned layout")
      ->capture_default_str();
  app.add_option("--max-sessions", options.sessions.max_sessions,
                 "live sessions at most; more are refused with RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(radsearch::Positive());
  app.add_option("--max-large-sessions", options.sessions.max_large_sessions,
                 "of them, sessions that keep a posterior over the source (bayes; dqn with a "
                 "source-plane model)")
      ->capture_default_str()
      ->check(radsearch::Positive());
  double session_memory_mib = options.sessions.max_session_memory_bytes / 1048576.0;
  app.add_option("--max-session-memory", session_memory_mib,
                 "MiB the live sessions may hold together, by the most each one states at its "
                 "start from its policy, area and max_steps (bayes on 64 x 64 for 512 moves: "
                 "~28 MiB; on 10 x 10: ~7.4 MiB); a search past it is refused with "
                 "RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(radsearch::Positive());
  app.add_option("--session-idle-timeout", options.sessions.idle_timeout_seconds,
                 "seconds after which an untouched session is freed")
      ->capture_default_str()
      ->check(radsearch::Positive());
  app.add_option("--stop-probability", options.sessions.stop_probability,
                 "source_reached when the estimate puts this probability on the source lying "
                 "within 0.75 m of the detector's node and the estimated position lies in "
                 "that node's square (models/session/search_session.h)")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  app.add_option("--heavy-threads", options.heavy_threads,
                 "threads for the heavy decisions of sessions that keep a posterior (bayes), so "
                 "that they cannot hold up the cheap ones; 0 = half the CPUs")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  radsearch::server::AddRedisFlags(
      app, &options.redis,
      "through which planner replicas share their searches, so that any replica answers any "
      "call and a restarted one loses none; records expire with --session-idle-timeout. "
      "Default: searches live in this process only");
  app.add_option("--poll-seconds", options.poll_seconds,
                 "how often the store is rescanned for new versions")
      ->capture_default_str()
      ->check(radsearch::Positive());
  if (std::optional<int> done = radsearch::ParseCommandLine(app, argc, argv, "radsearch-planner")) {
    return *done;
  }

  options.sessions.max_session_memory_bytes =
      static_cast<std::int64_t>(session_memory_mib * 1048576.0);
  using radsearch::planner::PlannerServer;
  return radsearch::server::ServeUntilSignal<PlannerServer>(
      "planner", server_flags, [&options] { return PlannerServer::Create(options); },
      [](PlannerServer& s) {
        return absl::StrCat("finishing running calls and shutting down (",
                            s.sessions().live_sessions(), " live sessions)");
      });
}

}  // namespace

// An exception that reaches here unwinds the server (its sessions end) and exits 1 with its
// message.
int main(int argc, char** argv) {
  return radsearch::RunToolMain("radsearch-planner", Main, argc, argv);
}
