// The servers' metrics in the Prometheus text format, served over HTTP at /metrics
// (--metrics-listen): every gRPC call by method and status code with its latency, counted by
// a server interceptor, and what each server reports of itself (live sessions, jobs, models,
// Redis) read from it at each scrape.
#ifndef RADSEARCH_SERVER_COMMON_METRICS_H_
#define RADSEARCH_SERVER_COMMON_METRICS_H_

#include <grpcpp/support/server_interceptor.h>
#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace prometheus {
class Exposer;
}

namespace radsearch::server {

// Label values and their value, as a scrape reads them.
using Samples = std::vector<std::pair<std::map<std::string, std::string>, double>>;

class Metrics {
 public:
  // Serves /metrics on `listen` (host:port; port 0 picks a free one, see port()); an empty
  // `listen` counts everything and serves nothing (Text() still renders it). `server` names
  // the server in the metrics' help ("planner"). INVALID_ARGUMENT / UNAVAILABLE when the
  // address cannot be served.
  static absl::StatusOr<std::unique_ptr<Metrics>> Create(const std::string& listen,
                                                         const std::string& server);
  ~Metrics();

  int port() const { return port_; }  // 0 when nothing is served.

  // A family read at each scrape: `read` gives its samples (a gauge, or a counter that only
  // grows). Names get the prefix "radsearch_". `read` runs on the exposer's threads and must
  // be thread-safe; whatever it reads must outlive this object or be removed first with
  // Clear().
  void AddGauge(const std::string& name, const std::string& help, std::function<Samples()> read);
  void AddCounter(const std::string& name, const std::string& help, std::function<Samples()> read);
  // Removes every family added above (before what they read goes).
  void Clear();

  // Counts one finished call (what the interceptor does).
  void CountCall(const std::string& method, const std::string& code, double seconds);
  // The interceptor that counts every call of a gRPC server (GrpcServerOptions::interceptors).
  std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> Interceptor();

  // What a scrape gets, rendered.
  std::string Text() const;

  // Thread-safe.

 private:
  class ReadAtScrape;
  Metrics() = default;

  std::shared_ptr<prometheus::Registry> registry_ = std::make_shared<prometheus::Registry>();
  std::shared_ptr<ReadAtScrape> read_;
  prometheus::Family<prometheus::Counter>* calls_ = nullptr;
  prometheus::Family<prometheus::Histogram>* latency_ = nullptr;
  std::mutex mu_;
  // The call label sets made so far, so that each is added once; guarded by mu_.
  std::map<std::pair<std::string, std::string>, prometheus::Counter*> call_counters_;
  std::map<std::string, prometheus::Histogram*> latencies_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  int port_ = 0;
};

class RedisClient;
// Adds Redis' commands and failures, as `redis` counts them (which must outlive the families).
void AddRedisMetrics(Metrics& metrics, const RedisClient* redis);

// The method label of a call: "radsearch.v1.SearchPlanner/Observe" for the methods the server
// knows (the generated descriptor pool's, health and reflection), "unknown" for any other, so
// that a client naming made-up methods cannot grow the metrics without bound.
std::string MethodLabel(const char* path);

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_METRICS_H_
