#include "server/common/grpc_server.h"

#include <grpc/support/log.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <sched.h>
#include <signal.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "server/common/log_budget.h"
#include "server/common/log_text.h"
#include "server/common/status_util.h"

namespace radsearch::server {

absl::StatusOr<std::unique_ptr<GrpcServer>> GrpcServer::Start(const GrpcServerOptions& options) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      MakeServerCredentials(options.tls);
  if (!credentials.ok()) return credentials.status();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(options.listen, *credentials, &port);
  builder.SetMaxReceiveMessageSize(options.max_receive_message_bytes);
  // A port another server holds is an error, not a silent share of its traffic.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  for (grpc::Service* s : options.services) builder.RegisterService(s);
  if (options.metrics != nullptr) {
    std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> counting;
    counting.push_back(options.metrics->Interceptor());
    builder.experimental().SetInterceptorCreators(std::move(counting));
  }
  std::unique_ptr<GrpcServer> server(new GrpcServer());
  server->server_ = builder.BuildAndStart();
  if (!server->server_ || port == 0) {
    return absl::UnavailableError(absl::StrCat(
        "cannot listen on ", options.listen,
        options.tls.enabled()
            ? " (address in use or invalid, or a certificate and key that do not match?)"
            : " (address in use or invalid?)"));
  }
  server->port_ = port;
  server->SetServing(false, {});
  server->unlogged_reporter_ = std::make_unique<PeriodicTask>(options.unlogged_report_seconds, [] {
    LogUnloggedAnswers();
    LogUnloggedGrpcLines();
  });
  return server;
}

GrpcServer::~GrpcServer() { Shutdown(); }

void GrpcServer::SetServing(bool serving, const std::vector<std::string>& service_names) {
  grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService();
  if (health == nullptr) return;
  health->SetServingStatus(serving);
  for (const std::string& name : service_names) health->SetServingStatus(name, serving);
}

void GrpcServer::Shutdown(double deadline_seconds) {
  if (shut_down_ || !server_) return;
  shut_down_ = true;
  SetServing(false, {});
  server_->Shutdown(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<int>(deadline_seconds * 1000)));
  server_->Wait();
  unlogged_reporter_.reset();
  LogUnloggedAnswers();
  LogUnloggedGrpcLines();
}

namespace {
sigset_t TerminationSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

void BlockTerminationSignals() {
  const sigset_t set = TerminationSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

std::string WaitForTerminationSignal() {
  const sigset_t set = TerminationSignals();
  int sig = 0;
  while (sigwait(&set, &sig) != 0) {
  }
  return sig == SIGINT ? "SIGINT" : "SIGTERM";
}

absl::Status PinToCpus(const std::string& list) {
  cpu_set_t set;
  CPU_ZERO(&set);
  const int cpus = static_cast<int>(std::thread::hardware_concurrency());
  auto bad = [&list](const std::string& why) {
    return absl::InvalidArgumentError(absl::StrCat("--cpus '", list, "': ", why));
  };
  for (absl::string_view part : absl::StrSplit(list, ',')) {
    std::vector<absl::string_view> range = absl::StrSplit(part, absl::MaxSplits('-', 1));
    int lo = 0, hi = 0;
    if (!absl::SimpleAtoi(range[0], &lo) ||
        !absl::SimpleAtoi(range.size() > 1 ? range[1] : range[0], &hi) || lo < 0 || hi < lo) {
      return bad("expected CPU numbers like 1, 0,2 or 0-3");
    }
    if (hi >= cpus) return bad(absl::StrCat("this machine has CPUs 0..", cpus - 1));
    for (int c = lo; c <= hi; ++c) CPU_SET(c, &set);
  }
  if (sched_setaffinity(0, sizeof(set), &set) != 0) return bad("sched_setaffinity failed");
  return absl::OkStatus();
}

void AddServerFlags(CLI::App& app, std::string* listen, ServerTls* tls, std::string* auth_file,
                    ServerFlags* flags) {
  app.add_option("--listen", *listen, "host:port to listen on (port 0: any free port)")
      ->capture_default_str();
  CLI::Option* cert = app.add_option(
      "--tls-cert", tls->cert_file,
      "PEM certificate chain to serve TLS with (with --tls-key); default: plaintext, for "
      "loopback and trusted networks");
  CLI::Option* key = app.add_option("--tls-key", tls->key_file, "PEM private key of --tls-cert");
  cert->needs(key);
  key->needs(cert);
  app.add_option("--tls-client-ca", tls->client_ca_file,
                 "PEM roots: require every client to present a certificate they verify "
                 "(mutual TLS)")
      ->needs(cert);
  app.add_option("--auth-file", *auth_file,
                 "JSON file of the identities that may call, by bearer token or client "
                 "certificate, and their roles (docs/security.md); without it every caller is "
                 "an admin, which is meant for loopback only");
  app.add_option("--log-level", flags->log_level, "trace, debug, info, warn, error, critical, off")
      ->capture_default_str();
  app.add_option("--cpus", flags->cpus,
                 "run on these CPUs only, e.g. 1 or 0-3 (fewer migrations: lower latency)");
}

void AddMetricsFlag(CLI::App& app, std::string* listen) {
  app.add_option("--metrics-listen", *listen,
                 "host:port to serve Prometheus metrics on, at /metrics (calls by method and "
                 "status code, latency, and the server's own figures; docs/operations.md); "
                 "default: none served");
}

void AddRedisFlags(CLI::App& app, RedisFlags* flags, const std::string& what) {
  app.add_option("--redis", flags->address, "Redis (host:port or redis://host:port/db) " + what);
  app.add_option("--redis-key-prefix", flags->key_prefix,
                 "prefix of every Redis key the server writes (several fleets on one Redis)")
      ->capture_default_str();
  app.add_option("--redis-password-file", flags->password_file,
                 "file holding the password Redis wants (its requirepass; a file keeps it out "
                 "of the process list)")
      ->check(CLI::ExistingFile);
}

absl::StatusOr<RedisClient::Options> RedisClientOptions(const RedisFlags& flags) {
  RedisClient::Options o;
  o.address = flags.address;
  if (flags.password_file.empty()) return o;
  std::ifstream in(flags.password_file);
  std::string password((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!password.empty() && (password.back() == '\n' || password.back() == '\r')) {
    password.pop_back();
  }
  if (!in.good() && !in.eof()) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot read the Redis password file ", flags.password_file));
  }
  if (password.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the Redis password file ", flags.password_file, " is empty"));
  }
  o.password = std::move(password);
  return o;
}

static LogBudget& GrpcLogBudget() {
  static LogBudget budget({kAnswerLogBurst, kAnswerLogLinesPerSecond});
  return budget;
}

void LogGrpcThroughSpdlog() {
  gpr_set_log_function([](gpr_log_func_args* args) {
    const spdlog::level::level_enum level =
        args->severity == GPR_LOG_SEVERITY_ERROR  ? spdlog::level::err
        : args->severity == GPR_LOG_SEVERITY_INFO ? spdlog::level::info
                                                  : spdlog::level::debug;
    if (!spdlog::should_log(level)) return;
    // A client can make gRPC log at will (a failed TLS handshake costs it nothing), so these
    // lines share a budget too.
    int64_t unlogged = 0;
    if (!GrpcLogBudget().Take(&unlogged)) return;
    spdlog::log(level, "grpc: {} ({}:{}){}", LogSafe(args->message), args->file, args->line,
                unlogged > 0
                    ? fmt::format(" ({} more gRPC lines before this one were not logged)", unlogged)
                    : "");
  });
}

void LogUnloggedGrpcLines() {
  const int64_t unlogged = GrpcLogBudget().TakeUnlogged();
  if (unlogged > 0) {
    spdlog::warn(
        "{} more gRPC log lines were not logged: past a burst of {}, they are logged at "
        "{:g} a second",
        unlogged, kAnswerLogBurst, kAnswerLogLinesPerSecond);
  }
}

void SilenceGrpcLogs() {
  gpr_set_log_function([](gpr_log_func_args*) {});
}

absl::Status SetLogLevel(const std::string& level) {
  const spdlog::level::level_enum l = spdlog::level::from_str(level);
  if (l == spdlog::level::off && level != "off") {
    return absl::InvalidArgumentError(absl::StrCat(
        "unknown log level '", level, "': trace, debug, info, warn, error, critical, off"));
  }
  spdlog::set_level(l);
  return absl::OkStatus();
}

}  // namespace radsearch::server
