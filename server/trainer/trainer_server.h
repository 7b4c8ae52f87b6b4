// A whole trainer: the job manager and the gRPC server around it.
#ifndef RADSEARCH_SERVER_TRAINER_TRAINER_SERVER_H_
#define RADSEARCH_SERVER_TRAINER_TRAINER_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/common/grpc_server.h"
#include "server/common/metrics.h"
#include "server/common/redis_client.h"
#include "server/trainer/job_manager.h"
#include "server/trainer/shared_job_queue.h"
#include "server/trainer/trainer_service.h"

namespace radsearch::trainer {

struct TrainerOptions {
  std::string listen = "127.0.0.1:50052";  // host:port; port 0 picks a free one.
  server::ServerTls tls;                   // Empty: plaintext.
  std::string auth_file;                   // server/common/auth.h; empty: open.
  JobManager::Options jobs;                // jobs.store_dir is required.
  // Redis that trainer workers share one job queue through (shared_job_queue.h), each on the
  // same model store; empty = this trainer's own queue, journaled in the store (job_manager.h).
  server::RedisFlags redis;
  double lease_seconds = 10.0;  // SharedJobQueue::Options::lease_seconds.
  std::string worker_name;      // SharedJobQueue::Options::worker_name.
  // host:port to serve Prometheus metrics on; port 0 picks a free one; empty = none.
  std::string metrics_listen;
};

// Health: SERVING once the journal is read. Thread-safe.
class TrainerServer {
 public:
  static absl::StatusOr<std::unique_ptr<TrainerServer>> Create(TrainerOptions options);
  ~TrainerServer();

  int port() const { return server_->port(); }
  int metrics_port() const { return metrics_ ? metrics_->port() : 0; }
  // Stops serving, then stops the running job with a checkpoint (it resumes on restart).
  void Shutdown();
  Jobs& jobs() { return *jobs_; }

 private:
  TrainerServer() = default;
  void AddMetrics();                          // The trainer's own figures, read at each scrape.
  std::unique_ptr<server::Metrics> metrics_;  // First made, last gone.
  server::Authenticator auth_;
  std::unique_ptr<server::RedisClient> redis_;
  std::unique_ptr<Jobs> jobs_;
  std::unique_ptr<TrainerService> service_;
  std::unique_ptr<server::GrpcServer> server_;
};

}  // namespace radsearch::trainer

#endif  // RADSEARCH_SERVER_TRAINER_TRAINER_SERVER_H_
