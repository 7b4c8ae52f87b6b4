// A whole trainer: the job manager and the gRPC server around it.
#ifndef RADSEARCH_SERVER_TRAINER_TRAINER_SERVER_H_
#define RADSEARCH_SERVER_TRAINER_TRAINER_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/common/grpc_server.h"
#include "server/trainer/job_manager.h"
#include "server/trainer/trainer_service.h"

namespace radsearch::trainer {

struct TrainerOptions {
  std::string listen = "127.0.0.1:50052";  // host:port; port 0 picks a free one.
  server::ServerTls tls;                   // Empty: plaintext.
  std::string auth_file;                   // server/common/auth.h; empty: open.
  JobManager::Options jobs;                // jobs.store_dir is required.
};

// Health: SERVING once the journal is read. Thread-safe.
class TrainerServer {
 public:
  static absl::StatusOr<std::unique_ptr<TrainerServer>> Create(TrainerOptions options);
  ~TrainerServer();

  int port() const { return server_->port(); }
  // Stops serving, then stops the running job with a checkpoint (it resumes on restart).
  void Shutdown();
  JobManager& jobs() { return *jobs_; }

 private:
  TrainerServer() = default;
  server::Authenticator auth_;
  std::unique_ptr<JobManager> jobs_;
  std::unique_ptr<TrainerService> service_;
  std::unique_ptr<server::GrpcServer> server_;
};

}  // namespace radsearch::trainer

#endif  // RADSEARCH_SERVER_TRAINER_TRAINER_SERVER_H_
