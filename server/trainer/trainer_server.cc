#include "server/trainer/trainer_server.h"

#include <spdlog/spdlog.h>

#include "server/common/auth.h"

namespace radsearch::trainer {

absl::StatusOr<std::unique_ptr<TrainerServer>> TrainerServer::Create(TrainerOptions options) {
  std::unique_ptr<TrainerServer> t(new TrainerServer());
  absl::StatusOr<server::Authenticator> auth =
      server::LoadAuthenticator(options.auth_file, options.tls);
  if (!auth.ok()) return auth.status();
  t->auth_ = *std::move(auth);
  absl::StatusOr<std::unique_ptr<JobManager>> jobs = JobManager::Create(options.jobs);
  if (!jobs.ok()) return jobs.status();
  t->jobs_ = *std::move(jobs);
  t->service_ = std::make_unique<TrainerService>(t->jobs_.get(), &t->auth_);
  server::GrpcServerOptions so;
  so.listen = options.listen;
  so.tls = options.tls;
  so.services = {t->service_.get()};
  absl::StatusOr<std::unique_ptr<server::GrpcServer>> server = server::GrpcServer::Start(so);
  if (!server.ok()) return server.status();
  t->server_ = *std::move(server);
  t->server_->SetServing(true, {v1::Trainer::service_full_name()});
  spdlog::info("trainer listening on port {}, {}, auth {} (radsearch {}, model store {})",
               t->port(), options.tls.Describe(), t->auth_.Describe(), RADSEARCH_VERSION,
               options.jobs.store_dir);
  server::WarnAboutExposure("trainer", options.listen, t->auth_, options.tls.enabled());
  return t;
}

TrainerServer::~TrainerServer() { Shutdown(); }

void TrainerServer::Shutdown() {
  if (service_) service_->Stop();
  if (server_) server_->Shutdown();
  jobs_.reset();
}

}  // namespace radsearch::trainer
