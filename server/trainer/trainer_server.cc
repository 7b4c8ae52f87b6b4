#include "server/trainer/trainer_server.h"

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "server/common/auth.h"
#include "server/common/proto_convert.h"

namespace radsearch::trainer {

absl::StatusOr<std::unique_ptr<TrainerServer>> TrainerServer::Create(TrainerOptions options) {
  std::unique_ptr<TrainerServer> t(new TrainerServer());
  absl::StatusOr<server::Authenticator> auth =
      server::LoadAuthenticator(options.auth_file, options.tls);
  if (!auth.ok()) return auth.status();
  t->auth_ = *std::move(auth);
  if (!options.metrics_listen.empty()) {
    absl::StatusOr<std::unique_ptr<server::Metrics>> metrics =
        server::Metrics::Create(options.metrics_listen, "trainer");
    if (!metrics.ok()) return metrics.status();
    t->metrics_ = *std::move(metrics);
  }
  if (options.redis.address.empty()) {
    absl::StatusOr<std::unique_ptr<JobManager>> jobs = JobManager::Create(options.jobs);
    if (!jobs.ok()) return jobs.status();
    t->jobs_ = *std::move(jobs);
  } else {
    absl::StatusOr<server::RedisClient::Options> ro = server::RedisClientOptions(options.redis);
    if (!ro.ok()) return ro.status();
    absl::StatusOr<std::unique_ptr<server::RedisClient>> redis = server::RedisClient::Connect(*ro);
    if (!redis.ok()) return redis.status();
    t->redis_ = *std::move(redis);
    SharedJobQueue::Options qo;
    qo.jobs = options.jobs;
    qo.key_prefix = options.redis.key_prefix;
    qo.lease_seconds = options.lease_seconds;
    qo.worker_name = options.worker_name;
    absl::StatusOr<std::unique_ptr<SharedJobQueue>> jobs =
        SharedJobQueue::Create(t->redis_.get(), std::move(qo));
    if (!jobs.ok()) return jobs.status();
    t->jobs_ = *std::move(jobs);
  }
  t->service_ = std::make_unique<TrainerService>(t->jobs_.get(), &t->auth_);
  server::GrpcServerOptions so;
  so.listen = options.listen;
  so.tls = options.tls;
  so.services = {t->service_.get()};
  so.metrics = t->metrics_.get();
  absl::StatusOr<std::unique_ptr<server::GrpcServer>> server = server::GrpcServer::Start(so);
  if (!server.ok()) return server.status();
  t->server_ = *std::move(server);
  t->server_->SetServing(true, {v1::Trainer::service_full_name()});
  if (t->metrics_) t->AddMetrics();
  spdlog::info("trainer listening on port {}, {}, auth {} (radsearch {}, model store {}, {})",
               t->port(), options.tls.Describe(), t->auth_.Describe(), RADSEARCH_VERSION,
               options.jobs.store_dir,
               t->redis_ ? absl::StrCat("job queue shared through Redis at ", t->redis_->endpoint())
                         : std::string("its own job queue"));
  if (t->metrics_) {
    spdlog::info("trainer serves its metrics on port {} (/metrics)", t->metrics_port());
  }
  server::WarnAboutExposure("trainer", options.listen, t->auth_, options.tls.enabled());
  return t;
}

TrainerServer::~TrainerServer() { Shutdown(); }

void TrainerServer::Shutdown() {
  if (service_) service_->Stop();
  if (server_) server_->Shutdown();
  if (metrics_) metrics_->Clear();  // The jobs they read go next.
  jobs_.reset();
}

void TrainerServer::AddMetrics() {
  using server::Samples;
  metrics_->AddGauge("trainer_jobs", "Fine-tune jobs known, by state", [this] {
    const std::map<v1::JobState, int> counts = jobs_->CountByState();
    Samples out;
    for (v1::JobState s : {v1::JOB_STATE_QUEUED, v1::JOB_STATE_RUNNING, v1::JOB_STATE_SUCCEEDED,
                           v1::JOB_STATE_FAILED, v1::JOB_STATE_CANCELLED}) {
      auto it = counts.find(s);
      out.push_back({{{"state", server::JobStateName(s)}},
                     static_cast<double>(it == counts.end() ? 0 : it->second)});
    }
    return out;
  });
  metrics_->AddCounter("trainer_episodes_total",
                       "Training episodes this trainer has run (rate(): episodes per second)",
                       [this] {
                         return Samples{{{}, double(jobs_->episodes_trained())}};
                       });
  if (redis_) server::AddRedisMetrics(*metrics_, redis_.get());
}

}  // namespace radsearch::trainer
