#include "client/planner_client.h"

#include <cmath>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/call.h"
#include "client/retry_pacer.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "server/common/proto_convert.h"
#include "server/common/status_util.h"

namespace radsearch::client {

PlannerClient::PlannerClient(std::shared_ptr<grpc::Channel> channel, double deadline_seconds)
    : channel_(std::move(channel)),
      deadline_seconds_(deadline_seconds),
      planner_(v1::SearchPlanner::NewStub(channel_)),
      registry_(v1::ModelRegistry::NewStub(channel_)) {}

absl::StatusOr<v1::StartSearchResponse> PlannerClient::StartSearch(
    const v1::StartSearchRequest& request, const std::string& affinity) {
  return UnaryCall<v1::StartSearchResponse>(
      deadline_seconds_, [&](grpc::ClientContext* c, v1::StartSearchResponse* r) {
        if (!affinity.empty()) c->AddMetadata(kSessionHeader, affinity);
        return planner_->StartSearch(c, request, r);
      });
}

absl::StatusOr<v1::Guidance> PlannerClient::Observe(const std::string& session_id,
                                                    const Measurement& m, std::uint32_t sequence,
                                                    const std::string& affinity) {
  v1::ObserveRequest request;
  request.set_session_id(session_id);
  request.set_sequence(sequence);
  *request.mutable_measurement() = server::MeasurementToProto(m);
  return UnaryCall<v1::Guidance>(deadline_seconds_, [&](grpc::ClientContext* c, v1::Guidance* r) {
    c->AddMetadata(kSessionHeader, affinity.empty() ? session_id : affinity);
    return planner_->Observe(c, request, r);
  });
}

absl::StatusOr<v1::EndSearchResponse> PlannerClient::EndSearch(const std::string& session_id,
                                                               bool refine_estimate,
                                                               const std::string& affinity) {
  v1::EndSearchRequest request;
  request.set_session_id(session_id);
  request.set_refine_estimate(refine_estimate);
  return UnaryCall<v1::EndSearchResponse>(
      deadline_seconds_, [&](grpc::ClientContext* c, v1::EndSearchResponse* r) {
        c->AddMetadata(kSessionHeader, affinity.empty() ? session_id : affinity);
        return planner_->EndSearch(c, request, r);
      });
}

absl::StatusOr<v1::ListPoliciesResponse> PlannerClient::ListPolicies() {
  return UnaryCall<v1::ListPoliciesResponse>(
      deadline_seconds_, [&](grpc::ClientContext* c, v1::ListPoliciesResponse* r) {
        return planner_->ListPolicies(c, v1::ListPoliciesRequest(), r);
      });
}

absl::StatusOr<v1::ListModelsResponse> PlannerClient::ListModels() {
  return UnaryCall<v1::ListModelsResponse>(
      deadline_seconds_, [&](grpc::ClientContext* c, v1::ListModelsResponse* r) {
        return registry_->ListModels(c, v1::ListModelsRequest(), r);
      });
}

absl::StatusOr<v1::ModelInfo> PlannerClient::GetModel(const std::string& name, int version) {
  v1::GetModelRequest request;
  request.set_name(name);
  request.set_version(version);
  return UnaryCall<v1::ModelInfo>(deadline_seconds_, [&](grpc::ClientContext* c, v1::ModelInfo* r) {
    return registry_->GetModel(c, request, r);
  });
}

absl::StatusOr<std::string> PlannerClient::Health(const std::string& service) {
  auto stub = grpc::health::v1::Health::NewStub(channel_);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  absl::StatusOr<grpc::health::v1::HealthCheckResponse> r =
      UnaryCall<grpc::health::v1::HealthCheckResponse>(
          deadline_seconds_,
          [&](grpc::ClientContext* c, grpc::health::v1::HealthCheckResponse* out) {
            return stub->Check(c, request, out);
          });
  if (!r.ok()) return r.status();
  return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(r->status());
}

namespace {

// A search's kSessionHeader value: random, so that a proxy's hash spreads searches evenly.
std::string AffinityKey() {
  std::random_device random;
  return absl::StrFormat("%08x%08x", random(), random());
}

// ObserveRequest.sequence of the measurement at `index` of a search's path.
std::uint32_t Number(size_t index) { return static_cast<std::uint32_t>(index + 1); }

}  // namespace

absl::StatusOr<DetectorSearch> RunDetectorSearch(
    PlannerClient& client, const Area& area, Cell start_node, Detector& detector,
    const RemoteSearchOptions& options,
    const std::function<void(const std::vector<Measurement>&, const v1::Guidance&)>& on_step) {
  v1::StartSearchRequest start;
  *start.mutable_area() = server::AreaToProto(area);
  *start.mutable_start() = server::CellToProto(start_node);
  start.set_policy(options.policy);
  start.set_model(options.model);
  start.set_model_version(options.model_version);
  start.set_background_cps(options.env.background_cps);
  start.set_max_steps(options.env.max_steps);
  start.set_seed(options.policy_seed);
  start.set_min_intensity_cps(options.min_intensity_cps);
  start.set_max_intensity_cps(options.max_intensity_cps);
  start.set_background_uncertainty(options.background_uncertainty);
  DetectorSearch out;
  // One key for every call of the search, its resumed sessions' included.
  const std::string affinity = AffinityKey();
  absl::StatusOr<v1::StartSearchResponse> started = client.StartSearch(start, affinity);
  if (!started.ok()) return started.status();
  out.started = *started;
  // A resumed session runs on the model version this one pinned.
  if (!started->model().empty()) {
    start.set_model(started->model());
    start.set_model_version(started->model_version());
  }
  std::string session = started->session_id();

  std::vector<Measurement>& path = out.path;
  // Starts a session in place of the lost one and replays every measurement but the last,
  // which the loop sends next; retries while the planner cannot be reached, until the
  // deadline.
  RetryPacer::Options pacing;
  pacing.seconds = options.resume_seconds;
  RetryPacer pacer(client.channel(), pacing);
  auto resume = [&](const absl::Status& lost) -> absl::Status {
    pacer.Reset();
    while (true) {
      absl::Status s = [&]() -> absl::Status {
        absl::StatusOr<v1::StartSearchResponse> again = client.StartSearch(start, affinity);
        if (!again.ok()) return again.status();
        session = again->session_id();
        for (size_t i = 0; i + 1 < path.size(); ++i) {
          if (absl::StatusOr<v1::Guidance> g =
                  client.Observe(session, path[i], Number(i), affinity);
              !g.ok())
            return g.status();
        }
        return absl::OkStatus();
      }();
      if (s.ok()) {
        ++out.resumed;
        return s;
      }
      if (!ServerCutOff(s) || !pacer.WaitForNextTry()) {
        return absl::Status(s.code(), absl::StrCat("the planner lost the session (", lost.message(),
                                                   ") and resuming it failed: ", s.message()));
      }
    }
  };
  // A restart shows as an unknown session (NOT_FOUND) or as a call cut off.
  auto resumable = [&](const absl::Status& s) {
    return options.resume_seconds > 0 && (absl::IsNotFound(s) || ServerCutOff(s));
  };
  // Ends the session on the way out of an error.
  auto fail = [&](const absl::Status& s) {
    client.EndSearch(session, false, affinity).IgnoreError();
    return s;
  };
  if (absl::Status s = detector.Started(*started); !s.ok()) return fail(s);
  absl::StatusOr<Measurement> first = detector.First();
  if (!first.ok()) return fail(first.status());
  path.push_back(*first);
  size_t lost_at = 0;  // The measurements sent when a session was last lost.
  while (true) {
    absl::StatusOr<v1::Guidance> g =
        client.Observe(session, path.back(), Number(path.size() - 1), affinity);
    if (ServerCutOff(g.status()) && options.resume_seconds > 0) {
      // The planner may hold the session still, or share it with the replica that answers
      // next: the same measurement again, by its number, is taken at most once.
      pacer.Reset();
      while (ServerCutOff(g.status()) && pacer.WaitForNextTry()) {
        g = client.Observe(session, path.back(), Number(path.size() - 1), affinity);
      }
    }
    if (resumable(g.status()) && lost_at != path.size()) {
      lost_at = path.size();
      client.EndSearch(session, false, affinity)
          .IgnoreError();  // Should the planner still hold it.
      if (absl::Status s = resume(g.status()); !s.ok()) return s;
      continue;
    }
    if (!g.ok()) return fail(g.status());
    out.last = *g;
    if (absl::Status s = detector.Answered(path.back()); !s.ok()) return fail(s);
    if (on_step) on_step(path, *g);
    const std::optional<Move> move = server::MoveFromProto(g->next_move());
    if (g->search_ended() || !move) break;
    absl::StatusOr<std::optional<Measurement>> next = detector.Next(*move);
    if (!next.ok()) return fail(next.status());
    if (!next->has_value()) break;
    path.push_back(**next);
  }
  absl::StatusOr<v1::EndSearchResponse> ended =
      client.EndSearch(session, options.refine_estimate, affinity);
  if (resumable(ended.status())) {
    // Lost since the last answer: the final estimate comes from a session that replays all.
    if (absl::Status s = resume(ended.status()); !s.ok()) return s;
    if (absl::StatusOr<v1::Guidance> g =
            client.Observe(session, path.back(), Number(path.size() - 1), affinity);
        !g.ok())
      return fail(g.status());
    ended = client.EndSearch(session, options.refine_estimate, affinity);
  }
  if (!ended.ok()) return ended.status();
  out.started.set_session_id(session);
  if (ended->has_final_estimate())
    out.estimate = server::EstimateFromProto(ended->final_estimate());
  return out;
}

namespace {

// The simulator as a detector: its step limit ends the search, not the source's node (the
// planner decides when to stop).
class SimulatedDetector final : public Detector {
 public:
  explicit SimulatedDetector(const SearchEnvOptions& options) : env_(WithoutEndAtSource(options)) {}

  absl::Status Reset(const Area& area, const EpisodeSpec& spec) { return env_.Reset(area, spec); }
  absl::StatusOr<Measurement> First() override {
    found_ = env_.position() == env_.source_node();
    return env_.first_measurement();
  }
  absl::StatusOr<std::optional<Measurement>> Next(Move move) override {
    if (env_.done()) return std::optional<Measurement>();
    const StepResult step = env_.Step(move);
    reward_ += step.reward;
    found_ = found_ || env_.position() == env_.source_node();
    return std::optional<Measurement>(step.measurement);
  }

  const SearchEnv& env() const { return env_; }
  double reward() const { return reward_; }
  bool found() const { return found_; }  // The detector stood on the source's node.

 private:
  static SearchEnvOptions WithoutEndAtSource(SearchEnvOptions o) {
    o.end_at_source = false;
    return o;
  }
  SearchEnv env_;
  double reward_ = 0.0;
  bool found_ = false;
};

}  // namespace

absl::StatusOr<RemoteSearch> RunRemoteSearch(
    PlannerClient& client, const Area& area, const EpisodeSpec& spec,
    const RemoteSearchOptions& options,
    const std::function<void(const std::vector<Measurement>&, const v1::Guidance&)>& on_step) {
  SimulatedDetector detector(options.env);
  if (absl::Status s = detector.Reset(area, spec); !s.ok()) return s;
  absl::StatusOr<DetectorSearch> run =
      RunDetectorSearch(client, area, spec.start, detector, options, on_step);
  if (!run.ok()) return run.status();
  RemoteSearch out;
  static_cast<SessionOutcome&>(out) = *run;
  out.record.policy = run->started.policy();
  out.record.path = std::move(run->path);
  out.record.total_reward = detector.reward();
  out.record.steps = static_cast<int>(out.record.path.size()) - 1;
  out.record.found = detector.found();
  out.record.oracle_steps = detector.env().paths().Distance(spec.start);
  out.record.estimate = run->estimate;
  out.source_reached = out.last.source_reached();
  out.final_distance = std::sqrt(SquaredDistance(CenterOf(detector.env().position()), spec.source));
  return out;
}

}  // namespace radsearch::client
