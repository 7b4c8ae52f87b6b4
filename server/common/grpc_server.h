// Server start-up shared by the planner and the trainer: listening port, health service,
// reflection, log level, and waiting for SIGINT / SIGTERM.
#ifndef RADSEARCH_SERVER_COMMON_GRPC_SERVER_H_
#define RADSEARCH_SERVER_COMMON_GRPC_SERVER_H_

#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/common/metrics.h"
#include "server/common/periodic_task.h"
#include "server/common/redis_client.h"
#include "server/common/tls.h"

namespace radsearch::server {

struct GrpcServerOptions {
  // host:port to listen on; port 0 picks a free one (see GrpcServer::port()).
  std::string listen = "127.0.0.1:50051";
  ServerTls tls;  // Empty: plaintext.
  // The services to serve; owned by the caller and outliving the server.
  std::vector<grpc::Service*> services;
  // Largest request accepted, bytes (a 64 x 64 area with every wall listed is ~40 KiB).
  int max_receive_message_bytes = 4 << 20;
  // How often the server logs how many failed calls went unlogged past the log budget with
  // no call since to report them (LogUnloggedAnswers); also once as it stops. <= 0: only then.
  double unlogged_report_seconds = 10;
  // Counts every call by method and status code, with its latency; null = none. Must outlive
  // the server.
  Metrics* metrics = nullptr;
};

// A started gRPC server with the standard health service (every service starts
// NOT_SERVING until SetServing) and v1alpha server reflection. Thread-safe.
class GrpcServer {
 public:
  static absl::StatusOr<std::unique_ptr<GrpcServer>> Start(const GrpcServerOptions& options);
  ~GrpcServer();

  int port() const { return port_; }
  // Sets the health status of the whole server ("") and of each named service.
  void SetServing(bool serving, const std::vector<std::string>& service_names);
  // Stops accepting calls, waits up to `deadline_seconds` for running ones, and logs the
  // failed calls left unlogged.
  void Shutdown(double deadline_seconds = 5.0);
  grpc::Server* server() { return server_.get(); }

 private:
  GrpcServer() = default;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<PeriodicTask> unlogged_reporter_;
  int port_ = 0;
  bool shut_down_ = false;
};

// Blocks SIGINT and SIGTERM in the calling thread and every thread it starts later; call
// first thing in main().
void BlockTerminationSignals();
// Waits for SIGINT or SIGTERM (blocked by BlockTerminationSignals) and returns its name.
std::string WaitForTerminationSignal();

// Restricts this process (the calling thread and every thread it starts later) to the
// CPUs of `list`: "1", "0,2" or "0-3". Keeping a server's threads on one core spares it the
// migrations that cost a loopback call about 15 % of its latency on a small machine.
// INVALID_ARGUMENT for a bad list or CPUs this machine does not have.
absl::Status PinToCpus(const std::string& list);

// Sends gRPC's own log lines (a client's failed TLS handshake, say) to spdlog as
// "grpc: MESSAGE (FILE:LINE)" at their own severity, so that a server logs in one format;
// escaped (LogSafe) and within a log budget like AnswerStatus's, since a client can provoke
// them at will.
void LogGrpcThroughSpdlog();
// Logs how many gRPC lines the budget left out since the last one logged (GrpcServer does,
// now and then and as it stops).
void LogUnloggedGrpcLines();
// Drops gRPC's own log lines: for a command-line tool whose error messages already carry
// what gRPC says.
void SilenceGrpcLogs();

// "trace", "debug", "info", "warn", "error", "critical" or "off".
absl::Status SetLogLevel(const std::string& level);

// The flags every server binary has, besides its own.
struct ServerFlags {
  std::string log_level = "info";
  std::string cpus;  // Empty: all CPUs.
};

// Adds --listen (into `listen`), --tls-cert, --tls-key and --tls-client-ca (into `tls`),
// --auth-file (into `auth_file`), --log-level and --cpus to `app`.
void AddServerFlags(CLI::App& app, std::string* listen, ServerTls* tls, std::string* auth_file,
                    ServerFlags* flags);

// Adds --metrics-listen (into `listen`): where the server serves its Prometheus metrics.
void AddMetricsFlag(CLI::App& app, std::string* listen);

// Where a server finds the Redis it shares state through.
struct RedisFlags {
  std::string address;                    // Empty: none.
  std::string key_prefix = "radsearch:";  // Of every key the server writes.
  std::string password_file;              // Empty: no password.
};
// Adds --redis (its help: "Redis (host:port or redis://host:port/db) " and `what`),
// --redis-key-prefix and --redis-password-file into `flags`.
void AddRedisFlags(CLI::App& app, RedisFlags* flags, const std::string& what);
// The client options of `flags` (the password read from its file); INVALID_ARGUMENT when the
// file cannot be read or is empty.
absl::StatusOr<RedisClient::Options> RedisClientOptions(const RedisFlags& flags);

// The end of a server binary's main(), after its flags are parsed: applies `flags` (CPU
// pinning before any thread starts, the log level), creates the server, waits for SIGINT
// or SIGTERM (blocked first thing in main() by BlockTerminationSignals), logs
// `stopping(server)`, shuts the server down and returns the exit code: 0, 1 when the
// server cannot start, 2 for bad flags.
template <typename Server>
int ServeUntilSignal(const std::string& name, const ServerFlags& flags,
                     const std::function<absl::StatusOr<std::unique_ptr<Server>>()>& create,
                     const std::function<std::string(Server&)>& stopping) {
  absl::Status s = flags.cpus.empty() ? absl::OkStatus() : PinToCpus(flags.cpus);
  if (s.ok()) s = SetLogLevel(flags.log_level);
  if (!s.ok()) {
    spdlog::critical("{}", s.ToString());
    return 2;
  }
  LogGrpcThroughSpdlog();
  absl::StatusOr<std::unique_ptr<Server>> server = create();
  if (!server.ok()) {
    spdlog::critical("cannot start the {}: {}", name, server.status().ToString());
    return 1;
  }
  const std::string signal = WaitForTerminationSignal();
  spdlog::info("{} received: {}", signal, stopping(**server));
  (*server)->Shutdown();
  spdlog::info("{} stopped", name);
  return 0;
}

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_GRPC_SERVER_H_
