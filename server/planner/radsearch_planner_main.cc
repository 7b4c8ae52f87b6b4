// radsearch-planner: serves live searches with the trained models of a model store.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include "server/common/grpc_server.h"
#include "server/planner/planner_server.h"

int main(int argc, char** argv) {
  radsearch::server::BlockTerminationSignals();
  radsearch::planner::PlannerOptions options;
  std::string log_level = "info";
  CLI::App app{
      "radsearch-planner: the search-planning server. Holds the trained models of a model "
      "store and steers live searches (gRPC radsearch.v1.SearchPlanner and ModelRegistry, "
      "plus grpc.health.v1 and server reflection). New model versions published into the "
      "store are picked up without a restart. Stops cleanly on SIGINT / SIGTERM."};
  app.add_option("--listen", options.listen, "host:port to listen on (port 0: any free port)")
      ->capture_default_str();
  app.add_option("--store", options.store_dir,
                 "model store folder (<store>/<model>/<version>/); default: the shipped one");
  app.add_option("--default-model", options.default_model,
                 "model for sessions that name none and match no fine-tuned layout")
      ->capture_default_str();
  app.add_option("--max-sessions", options.sessions.max_sessions,
                 "live sessions at most; more are refused with RESOURCE_EXHAUSTED")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--session-idle-timeout", options.sessions.idle_timeout_seconds,
                 "seconds after which an untouched session is freed")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--stop-probability", options.sessions.stop_probability,
                 "source_reached when the estimate puts this probability on the detector's node")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1.0));
  app.add_option("--poll-seconds", options.poll_seconds,
                 "how often the store is rescanned for new versions")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical, off")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (absl::Status s = radsearch::server::SetLogLevel(log_level); !s.ok()) {
    spdlog::critical("{}", std::string(s.message()));
    return 2;
  }
  absl::StatusOr<std::unique_ptr<radsearch::planner::PlannerServer>> server =
      radsearch::planner::PlannerServer::Create(options);
  if (!server.ok()) {
    spdlog::critical("cannot start the planner: {}", server.status().ToString());
    return 1;
  }
  const std::string signal = radsearch::server::WaitForTerminationSignal();
  spdlog::info("{} received: finishing running calls and shutting down ({} live sessions)", signal,
               (*server)->sessions().live_sessions());
  (*server)->Shutdown();
  spdlog::info("planner stopped");
  return 0;
}
