#include "client/load_generator.h"

#include <grpcpp/alarm.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/strings/str_format.h"
#include "client/call.h"
#include "models/sim/random.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"
#include "radsearch/v1/radsearch.grpc.pb.h"
#include "server/common/proto_convert.h"
#include "server/common/status_util.h"

namespace radsearch::client {
namespace {

using Clock = std::chrono::steady_clock;

struct Shared {
  Shared(v1::SearchPlanner::Stub* s, const LoadOptions* o)
      : stub(s), options(o), scenarios(o->area, o->start, o->intensity_cps) {}
  v1::SearchPlanner::Stub* stub;
  const LoadOptions* options;
  TestScenarios scenarios;
  std::atomic<bool> measuring{false};
  std::atomic<bool> stopping{false};
  std::atomic<std::int64_t> searches{0};
  std::atomic<std::int64_t> errors{0};
  std::atomic<std::uint64_t> next_search{0};
  std::mutex mu;
  std::condition_variable idle;
  int running = 0;  // Sessions still looping.
  std::string first_error;
};

// The simulated detectors' environment: the planner, not the simulator, ends a search.
SearchEnvOptions BenchEnvOptions() {
  SearchEnvOptions o;
  o.end_at_source = false;
  return o;
}

// One detector: a loop of searches, each call issued from the previous one's callback.
class Detector {
 public:
  explicit Detector(Shared* shared) : shared_(shared), env_(BenchEnvOptions()) {}

  void Begin() { StartSearch(); }
  const std::vector<double>& latencies_us() const { return latencies_us_; }
  std::int64_t observations() const { return observations_; }

 private:
  // Counts an error; the report keeps the first one's "CODE: message".
  void Record(const absl::Status& status) {
    shared_->errors.fetch_add(1);
    std::lock_guard<std::mutex> lock(shared_->mu);
    if (shared_->first_error.empty()) shared_->first_error = status.ToString();
  }

  void Fail(const grpc::Status& status) {
    Record(server::FromGrpcStatus(status));
    if (shared_->stopping.load()) return Stop();
    // Carry on with a fresh search (a planner restart or a freed session, say), after a pause.
    // A new alarm each time: the last one's callback may still be returning on another thread
    // (it started the call that failed), and its alarm keeps itself alive until it has.
    retry_ = std::make_unique<grpc::Alarm>();
    retry_->Set(std::chrono::system_clock::now() +
                    std::chrono::microseconds(static_cast<std::int64_t>(kRetryPauseSeconds * 1e6)),
                [this](bool) { StartSearch(); });
  }

  void Stop() {
    std::lock_guard<std::mutex> lock(shared_->mu);
    if (--shared_->running == 0) shared_->idle.notify_all();
  }

  void StartSearch() {
    if (shared_->stopping.load()) return Stop();
    const std::uint64_t i = shared_->next_search.fetch_add(1);
    const Scenario sc = shared_->scenarios.Generate(DeriveSeed(shared_->options->seed, i));
    // RunLoad checked a first scenario; one that still fails ends this session, counted.
    if (absl::Status s = env_.Reset(sc.area, sc.spec); !s.ok()) {
      Record(s);
      return Stop();
    }
    start_request_.Clear();
    *start_request_.mutable_area() = server::AreaToProto(sc.area);
    *start_request_.mutable_start() = server::CellToProto(sc.spec.start);
    start_request_.set_policy(shared_->options->policy);
    start_request_.set_seed(i);
    // The search's calls share one key, which a proxy in front of replicas hashes.
    affinity_ = absl::StrFormat("%016x", DeriveSeed(shared_->options->seed ^ 0x5eed, i));
    ctx_ = std::make_unique<grpc::ClientContext>();
    ctx_->AddMetadata(kSessionHeader, affinity_);
    shared_->stub->async()->StartSearch(
        ctx_.get(), &start_request_, &start_response_, [this](const grpc::Status& s) {
          if (!s.ok()) return Fail(s);
          observe_request_.set_session_id(start_response_.session_id());
          Observe(env_.first_measurement());
        });
  }

  void Observe(const Measurement& m) {
    *observe_request_.mutable_measurement() = server::MeasurementToProto(m);
    observe_request_.set_sequence(env_.steps() + 1);
    ctx_ = std::make_unique<grpc::ClientContext>();
    ctx_->AddMetadata(kSessionHeader, affinity_);
    const Clock::time_point sent = Clock::now();
    shared_->stub->async()->Observe(
        ctx_.get(), &observe_request_, &guidance_, [this, sent](const grpc::Status& s) {
          if (!s.ok()) return Fail(s);
          if (shared_->measuring.load()) {
            latencies_us_.push_back(
                std::chrono::duration<double, std::micro>(Clock::now() - sent).count());
            ++observations_;
          }
          const std::optional<Move> move = server::MoveFromProto(guidance_.next_move());
          if (guidance_.search_ended() || !move || env_.done() || shared_->stopping.load()) {
            return EndSearch();
          }
          const Measurement next = env_.Step(*move).measurement;
          if (!(shared_->options->dwell_seconds > 0.0)) return Observe(next);
          // The next measurement after the dwell (a new alarm: see Fail).
          pace_ = std::make_unique<grpc::Alarm>();
          pace_->Set(std::chrono::system_clock::now() +
                         std::chrono::microseconds(
                             static_cast<std::int64_t>(shared_->options->dwell_seconds * 1e6)),
                     [this, next](bool) { Observe(next); });
        });
  }

  void EndSearch() {
    end_request_.set_session_id(start_response_.session_id());
    ctx_ = std::make_unique<grpc::ClientContext>();
    ctx_->AddMetadata(kSessionHeader, affinity_);
    shared_->stub->async()->EndSearch(ctx_.get(), &end_request_, &end_response_,
                                      [this](const grpc::Status& s) {
                                        if (!s.ok()) return Fail(s);
                                        if (shared_->measuring.load()) shared_->searches++;
                                        StartSearch();
                                      });
  }

  Shared* shared_;
  SearchEnv env_;
  std::unique_ptr<grpc::ClientContext> ctx_;
  std::string affinity_;                // kSessionHeader of the current search.
  std::unique_ptr<grpc::Alarm> retry_;  // Paces the next search after a failed call.
  std::unique_ptr<grpc::Alarm> pace_;   // The dwell before the next measurement.
  v1::StartSearchRequest start_request_;
  v1::StartSearchResponse start_response_;
  v1::ObserveRequest observe_request_;
  v1::Guidance guidance_;
  v1::EndSearchRequest end_request_;
  v1::EndSearchResponse end_response_;
  std::vector<double> latencies_us_;
  std::int64_t observations_ = 0;
};

double Percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

}  // namespace

absl::StatusOr<LoadReport> RunLoad(const std::shared_ptr<grpc::Channel>& channel,
                                   const LoadOptions& options) {
  if (options.sessions < 1) return absl::InvalidArgumentError("sessions must be >= 1");
  if (!(options.seconds > 0.0)) return absl::InvalidArgumentError("seconds must be > 0");
  if (!(options.dwell_seconds >= 0.0)) return absl::InvalidArgumentError("dwell must be >= 0");
  auto stub = v1::SearchPlanner::NewStub(channel);
  Shared shared(stub.get(), &options);
  {
    // A scenario the simulated detectors cannot run (a negative intensity, say) is an error
    // before any call, not sessions that stop without a word.
    SearchEnv env(BenchEnvOptions());
    const Scenario sc = shared.scenarios.Generate(DeriveSeed(options.seed, 0));
    if (absl::Status s = env.Reset(sc.area, sc.spec); !s.ok()) return s;
  }
  {
    // One synchronous search start first, so that a wrong address or policy is an error.
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::StartSearchRequest probe;
    *probe.mutable_area() = server::AreaToProto(options.area);
    *probe.mutable_start() = server::CellToProto(options.start);
    probe.set_policy(options.policy);
    v1::StartSearchResponse started;
    const grpc::Status s = stub->StartSearch(&ctx, probe, &started);
    if (!s.ok()) return server::FromGrpcStatus(s);
    grpc::ClientContext end_ctx;
    v1::EndSearchRequest end;
    end.set_session_id(started.session_id());
    v1::EndSearchResponse ended;
    stub->EndSearch(&end_ctx, end, &ended);
  }
  std::vector<std::unique_ptr<Detector>> detectors;
  detectors.reserve(static_cast<size_t>(options.sessions));
  for (int i = 0; i < options.sessions; ++i)
    detectors.push_back(std::make_unique<Detector>(&shared));
  shared.running = options.sessions;
  for (auto& d : detectors) d->Begin();

  std::this_thread::sleep_for(std::chrono::duration<double>(options.warmup_seconds));
  const Clock::time_point t0 = Clock::now();
  shared.measuring = true;
  std::this_thread::sleep_for(std::chrono::duration<double>(options.seconds));
  shared.measuring = false;
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  shared.stopping = true;
  {
    std::unique_lock<std::mutex> lock(shared.mu);
    shared.idle.wait(lock, [&] { return shared.running == 0; });
  }

  LoadReport r;
  std::vector<double> all;
  for (const auto& d : detectors) {
    all.insert(all.end(), d->latencies_us().begin(), d->latencies_us().end());
    r.observations += d->observations();
  }
  r.searches = shared.searches.load();
  r.errors = shared.errors.load();
  r.first_error = shared.first_error;
  r.seconds = seconds;
  r.observations_per_second = static_cast<double>(r.observations) / seconds;
  r.p50_us = Percentile(all, 0.50);
  r.p90_us = Percentile(all, 0.90);
  r.p99_us = Percentile(all, 0.99);
  r.max_us = all.empty() ? 0.0 : *std::max_element(all.begin(), all.end());
  return r;
}

}  // namespace radsearch::client
