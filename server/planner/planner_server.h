// A whole planner: model registry, session manager, and the gRPC server around them.
#ifndef RADSEARCH_SERVER_PLANNER_PLANNER_SERVER_H_
#define RADSEARCH_SERVER_PLANNER_PLANNER_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/common/grpc_server.h"
#include "server/common/redis_client.h"
#include "server/common/work_pool.h"
#include "server/planner/model_registry.h"
#include "server/planner/planner_service.h"
#include "server/planner/session_manager.h"
#include "server/planner/session_store.h"

namespace radsearch::planner {

struct PlannerOptions {
  std::string listen = "127.0.0.1:50051";  // host:port; port 0 picks a free one.
  server::ServerTls tls;                   // Empty: plaintext.
  std::string auth_file;                   // server/common/auth.h; empty: open.
  std::string store_dir;                   // Model store; empty = the shipped one.
  std::string default_model = kDefaultModelName;
  double poll_seconds = 2.0;  // How often the store is rescanned for new versions.
  // Threads that make the heavy decisions (sessions that keep a posterior), apart from the
  // threads that answer every other call; 0 = half the CPUs, at least 1; < 0 = none, they run
  // with the rest (to measure what the pool is for). At most max_queued_heavy wait; more are
  // refused with RESOURCE_EXHAUSTED.
  int heavy_threads = 0;
  int max_queued_heavy = 1024;
  SessionManager::Options sessions;
  // Redis that planner replicas share the records of their searches through, so that any of
  // them answers any call (server/common/redis_client.h: host:port or redis://host:port/db);
  // an empty address = every search lives in this process only.
  server::RedisFlags redis;
  // host:port to serve Prometheus metrics on (server/common/metrics.h); port 0 picks a free
  // one (metrics_port()); empty = none.
  std::string metrics_listen;
};

// Health: NOT_SERVING until the registry holds a model, SERVING from then on (checked at
// every rescan). Thread-safe.
class PlannerServer {
 public:
  static absl::StatusOr<std::unique_ptr<PlannerServer>> Create(const PlannerOptions& options);
  ~PlannerServer();

  int port() const { return server_->port(); }
  int metrics_port() const { return metrics_ ? metrics_->port() : 0; }
  // Ends the open Survey streams, then stops the server (waiting up to 5 s for running
  // calls).
  void Shutdown();
  ModelRegistry& registry() { return *registry_; }
  SessionManager& sessions() { return *sessions_; }
  // The client of the shared session records; null without --redis.
  const server::RedisClient* redis() const { return redis_.get(); }

 private:
  PlannerServer() = default;
  void UpdateHealth();
  // The planner's own figures, read at each scrape.
  void AddMetrics();

  std::unique_ptr<server::Metrics> metrics_;  // First made, last gone.
  server::Authenticator auth_;
  std::unique_ptr<server::RedisClient> redis_;
  std::unique_ptr<SessionStore> store_;  // Before sessions_, which uses it.
  std::unique_ptr<ModelRegistry> registry_;
  std::unique_ptr<SessionManager> sessions_;
  std::unique_ptr<server::WorkPool> heavy_;  // Outlives the server's calls.
  std::unique_ptr<PlannerService> planner_service_;
  std::unique_ptr<RegistryService> registry_service_;
  std::unique_ptr<server::GrpcServer> server_;
};

}  // namespace radsearch::planner

#endif  // RADSEARCH_SERVER_PLANNER_PLANNER_SERVER_H_
