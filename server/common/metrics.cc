#include "server/common/metrics.h"

#include <google/protobuf/descriptor.h>
#include <prometheus/exposer.h>
#include <prometheus/text_serializer.h>

#include <chrono>
#include <exception>
#include <set>
#include <unordered_map>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "radsearch/v1/radsearch.pb.h"
#include "server/common/redis_client.h"

namespace radsearch::server {

namespace {

constexpr char kPrefix[] = "radsearch_";

// Observe answers in well under a millisecond; a fine-tune's calls and a bayes decision on a
// large site take up to seconds.
const prometheus::Histogram::BucketBoundaries& LatencyBuckets() {
  static const auto* b = new prometheus::Histogram::BucketBoundaries{
      25e-6, 50e-6, 100e-6, 150e-6, 250e-6, 500e-6, 1e-3, 2.5e-3, 5e-3, 10e-3,
      25e-3, 50e-3, 100e-3, 250e-3, 500e-3, 1.0,    2.5,  5.0,    10.0};
  return *b;
}

struct ReadFamily {
  std::string name;
  std::string help;
  prometheus::MetricType type;
  std::function<Samples()> read;
};

}  // namespace

// The families that are read from the servers at each scrape.
class Metrics::ReadAtScrape final : public prometheus::Collectable {
 public:
  void Add(ReadFamily f) {
    std::lock_guard<std::mutex> lock(mu_);
    families_.push_back(std::move(f));
  }
  void Clear() {
    std::lock_guard<std::mutex> lock(mu_);
    families_.clear();
  }
  std::vector<prometheus::MetricFamily> Collect() const override {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<prometheus::MetricFamily> out;
    for (const ReadFamily& f : families_) {
      prometheus::MetricFamily family;
      family.name = f.name;
      family.help = f.help;
      family.type = f.type;
      for (const auto& [labels, value] : f.read()) {
        prometheus::ClientMetric m;
        for (const auto& [name, label] : labels) m.label.push_back({name, label});
        if (f.type == prometheus::MetricType::Counter) {
          m.counter.value = value;
        } else {
          m.gauge.value = value;
        }
        family.metric.push_back(std::move(m));
      }
      out.push_back(std::move(family));
    }
    return out;
  }

 private:
  mutable std::mutex mu_;  // Held through a scrape, so that Clear() waits for it.
  std::vector<ReadFamily> families_;
};

namespace {

class CallInterceptor final : public grpc::experimental::Interceptor {
 public:
  CallInterceptor(Metrics* metrics, std::string method)
      : metrics_(metrics), method_(std::move(method)), began_(std::chrono::steady_clock::now()) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status status = methods->GetSendStatus();
      metrics_->CountCall(
          method_, absl::StatusCodeToString(static_cast<absl::StatusCode>(status.error_code())),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - began_).count());
    }
    methods->Proceed();
  }

 private:
  Metrics* metrics_;
  std::string method_;
  std::chrono::steady_clock::time_point began_;
};

class CallInterceptorFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit CallInterceptorFactory(Metrics* metrics) : metrics_(metrics) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new CallInterceptor(metrics_, Label(info->method()));
  }

 private:
  // MethodLabel, remembered for the paths that are methods (a bounded set): every call
  // creates an interceptor.
  std::string Label(const char* path) {
    const std::string key = path == nullptr ? "" : path;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (auto it = labels_.find(key); it != labels_.end()) return it->second;
    }
    std::string label = MethodLabel(path);
    if (label != "unknown") {
      std::lock_guard<std::mutex> lock(mu_);
      labels_.emplace(key, label);
    }
    return label;
  }

  Metrics* metrics_;
  std::mutex mu_;
  std::unordered_map<std::string, std::string> labels_;  // Guarded by mu_.
};

}  // namespace

void AddRedisMetrics(Metrics& metrics, const RedisClient* redis) {
  metrics.AddCounter("redis_commands_total", "Commands sent to Redis", [redis] {
    return Samples{{{}, static_cast<double>(redis->commands())}};
  });
  metrics.AddCounter("redis_errors_total",
                     "Commands to Redis that failed (unreachable, timed out or refused)", [redis] {
                       return Samples{{{}, static_cast<double>(redis->errors())}};
                     });
}

std::string MethodLabel(const char* path) {
  static const auto* known =
      new std::set<std::string>{"grpc.health.v1.Health/Check", "grpc.health.v1.Health/Watch",
                                "grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo"};
  std::string name = path == nullptr ? "" : path;
  if (!name.empty() && name.front() == '/') name.erase(0, 1);
  if (known->count(name) > 0) return name;
  const size_t slash = name.find('/');
  if (slash == std::string::npos || name.find('/', slash + 1) != std::string::npos) {
    return "unknown";
  }
  // The API's descriptors register when the generated code is first used: use it here.
  static const bool registered = v1::Area::descriptor() != nullptr;
  (void)registered;
  const std::string dotted = absl::StrReplaceAll(name, {{"/", "."}});
  if (google::protobuf::DescriptorPool::generated_pool()->FindMethodByName(dotted) == nullptr) {
    return "unknown";
  }
  return name;
}

absl::StatusOr<std::unique_ptr<Metrics>> Metrics::Create(const std::string& listen,
                                                         const std::string& server) {
  std::unique_ptr<Metrics> m(new Metrics());
  m->read_ = std::make_shared<ReadAtScrape>();
  m->calls_ = &prometheus::BuildCounter()
                   .Name(absl::StrCat(kPrefix, "grpc_calls_total"))
                   .Help(absl::StrCat("gRPC calls the ", server,
                                      " has answered, by method and status code"))
                   .Register(*m->registry_);
  m->latency_ = &prometheus::BuildHistogram()
                     .Name(absl::StrCat(kPrefix, "grpc_call_seconds"))
                     .Help(absl::StrCat("Time from a call's arrival at the ", server,
                                        " to its answer, by method"))
                     .Register(*m->registry_);
  if (!listen.empty()) {
    const size_t colon = listen.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == listen.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--metrics-listen '", listen, "' is not host:port"));
    }
    try {
      m->exposer_ = std::make_unique<prometheus::Exposer>(listen, 2);
    } catch (const std::exception& e) {
      return absl::UnavailableError(
          absl::StrCat("cannot serve metrics on ", listen, ": ", e.what()));
    }
    m->exposer_->RegisterCollectable(m->registry_);
    m->exposer_->RegisterCollectable(m->read_);
    const std::vector<int> ports = m->exposer_->GetListeningPorts();
    m->port_ = ports.empty() ? 0 : ports.front();
  }
  return m;
}

Metrics::~Metrics() {
  exposer_.reset();  // No scrape runs past here.
}

void Metrics::AddGauge(const std::string& name, const std::string& help,
                       std::function<Samples()> read) {
  read_->Add({kPrefix + name, help, prometheus::MetricType::Gauge, std::move(read)});
}

void Metrics::AddCounter(const std::string& name, const std::string& help,
                         std::function<Samples()> read) {
  read_->Add({kPrefix + name, help, prometheus::MetricType::Counter, std::move(read)});
}

void Metrics::Clear() { read_->Clear(); }

void Metrics::CountCall(const std::string& method, const std::string& code, double seconds) {
  prometheus::Counter* counter;
  prometheus::Histogram* latency;
  {
    std::lock_guard<std::mutex> lock(mu_);
    prometheus::Counter*& c = call_counters_[{method, code}];
    if (c == nullptr) c = &calls_->Add({{"method", method}, {"code", code}});
    counter = c;
    prometheus::Histogram*& h = latencies_[method];
    if (h == nullptr) h = &latency_->Add({{"method", method}}, LatencyBuckets());
    latency = h;
  }
  counter->Increment();
  latency->Observe(seconds);
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> Metrics::Interceptor() {
  return std::make_unique<CallInterceptorFactory>(this);
}

std::string Metrics::Text() const {
  std::vector<prometheus::MetricFamily> families = registry_->Collect();
  std::vector<prometheus::MetricFamily> read = read_->Collect();
  families.insert(families.end(), read.begin(), read.end());
  return prometheus::TextSerializer().Serialize(families);
}

}  // namespace radsearch::server
