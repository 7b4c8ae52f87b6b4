#include "server/planner/planner_server.h"

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "models/policy/policy_registry.h"
#include "server/common/auth.h"

namespace radsearch::planner {

absl::StatusOr<std::unique_ptr<PlannerServer>> PlannerServer::Create(
    const PlannerOptions& options) {
  std::unique_ptr<PlannerServer> p(new PlannerServer());
  if (!options.metrics_listen.empty()) {
    absl::StatusOr<std::unique_ptr<server::Metrics>> metrics =
        server::Metrics::Create(options.metrics_listen, "planner");
    if (!metrics.ok()) return metrics.status();
    p->metrics_ = *std::move(metrics);
  }
  absl::StatusOr<server::Authenticator> auth =
      server::LoadAuthenticator(options.auth_file, options.tls);
  if (!auth.ok()) return auth.status();
  p->auth_ = *std::move(auth);
  ModelRegistry::Options ro;
  ro.store_dir = options.store_dir.empty() ? PretrainedStoreDir() : options.store_dir;
  ro.default_model = options.default_model;
  ro.poll_seconds = options.poll_seconds;
  ro.on_change = [raw = p.get()] { raw->UpdateHealth(); };
  absl::StatusOr<std::unique_ptr<ModelRegistry>> registry = ModelRegistry::Create(ro);
  if (!registry.ok()) return registry.status();
  p->registry_ = *std::move(registry);
  SessionManager::Options so_sessions = options.sessions;
  if (!options.redis.address.empty()) {
    absl::StatusOr<server::RedisClient::Options> redis = server::RedisClientOptions(options.redis);
    if (!redis.ok()) return redis.status();
    absl::StatusOr<std::unique_ptr<server::RedisClient>> client =
        server::RedisClient::Connect(*redis);
    if (!client.ok()) return client.status();
    p->redis_ = *std::move(client);
    SessionStore::Options store;
    store.key_prefix = options.redis.key_prefix;
    store.ttl_seconds = options.sessions.idle_timeout_seconds;
    p->store_ = std::make_unique<SessionStore>(p->redis_.get(), store);
    so_sessions.store = p->store_.get();
  }
  p->sessions_ = std::make_unique<SessionManager>(so_sessions, p->registry_.get());
  if (options.heavy_threads >= 0) {
    p->heavy_ = std::make_unique<server::WorkPool>(
        options.heavy_threads > 0 ? options.heavy_threads : server::HalfTheCpus(),
        options.max_queued_heavy);
  }
  p->planner_service_ =
      std::make_unique<PlannerService>(p->sessions_.get(), &p->auth_, p->heavy_.get());
  p->registry_service_ = std::make_unique<RegistryService>(p->registry_.get(), &p->auth_);
  server::GrpcServerOptions so;
  so.listen = options.listen;
  so.tls = options.tls;
  so.services = {p->planner_service_.get(), p->registry_service_.get()};
  so.metrics = p->metrics_.get();
  absl::StatusOr<std::unique_ptr<server::GrpcServer>> server = server::GrpcServer::Start(so);
  if (!server.ok()) return server.status();
  p->server_ = *std::move(server);
  p->UpdateHealth();
  if (p->metrics_) p->AddMetrics();
  spdlog::info(
      "planner listening on port {}, {}, auth {} (radsearch {}, model store {}, {} model "
      "versions, {} thread(s) for heavy decisions, sessions {})",
      p->port(), options.tls.Describe(), p->auth_.Describe(), RADSEARCH_VERSION, ro.store_dir,
      p->registry_->List().size(), p->heavy_ ? p->heavy_->threads() : 0,
      p->redis_ ? absl::StrCat("shared through Redis at ", p->redis_->endpoint())
                : "in this process");
  if (p->metrics_) {
    spdlog::info("planner serves its metrics on port {} (/metrics)", p->metrics_port());
  }
  server::WarnAboutExposure("planner", options.listen, p->auth_, options.tls.enabled());
  if (p->registry_->List().empty()) {
    const PolicyRegistry& policies = PolicyRegistry::Global();
    spdlog::warn(
        "the model store holds no model yet: policy {} answers NOT_FOUND until a version is "
        "published there; {} need none",
        policies.ServedNames(true), policies.ServedNames(false));
  }
  return p;
}

void PlannerServer::Shutdown() {
  if (planner_service_) planner_service_->Stop();
  if (server_) server_->Shutdown();
}

void PlannerServer::AddMetrics() {
  using server::Samples;
  metrics_->AddGauge("planner_live_sessions", "Live searches this planner holds, by policy",
                     [this] {
                       Samples out;
                       for (const auto& [policy, n] : sessions_->LiveSessionsByPolicy()) {
                         out.push_back({{{"policy", policy}}, static_cast<double>(n)});
                       }
                       return out;
                     });
  metrics_->AddGauge("planner_session_memory_bytes",
                     "Memory the live searches may hold together, by the most each states", [this] {
                       return Samples{{{}, double(sessions_->reserved_bytes())}};
                     });
  metrics_->AddCounter("planner_sessions_rebuilt_total",
                       "Searches rebuilt from their shared record in Redis by replaying it",
                       [this] {
                         return Samples{{{}, double(sessions_->rebuilt_sessions())}};
                       });
  metrics_->AddGauge("planner_model_versions", "Model versions loaded and served, by model",
                     [this] {
                       std::map<std::string, int> by_model;
                       for (const auto& m : registry_->List()) ++by_model[m->version.name];
                       Samples out;
                       for (const auto& [model, n] : by_model) {
                         out.push_back({{{"model", model}}, static_cast<double>(n)});
                       }
                       return out;
                     });
  if (redis_) server::AddRedisMetrics(*metrics_, redis_.get());
}

PlannerServer::~PlannerServer() {
  Shutdown();
  if (metrics_) metrics_->Clear();  // What the scrapes read goes next.
  heavy_.reset();  // Empty by now: the server's shutdown waited for the calls it held.
  // The registry's poller may call UpdateHealth: stop it before the server goes.
  registry_.reset();
}

void PlannerServer::UpdateHealth() {
  if (!server_) return;
  const bool serving = !registry_->empty();
  server_->SetServing(
      serving, {v1::SearchPlanner::service_full_name(), v1::ModelRegistry::service_full_name()});
}

}  // namespace radsearch::planner
