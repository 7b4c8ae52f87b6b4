// A client of the planner (SearchPlanner, ModelRegistry and health), and a search through it
// for any detector: a simulated one, or a real one whose counts come in as text.
#ifndef RADSEARCH_CLIENT_PLANNER_CLIENT_H_
#define RADSEARCH_CLIENT_PLANNER_CLIENT_H_

#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/call.h"
#include "models/eval/search_runner.h"
#include "models/sim/area.h"
#include "models/sim/search_env.h"
#include "radsearch/v1/radsearch.grpc.pb.h"

namespace radsearch::client {

// Blocking calls with a per-call deadline; every failure is the server's status (or
// UNAVAILABLE / DEADLINE_EXCEEDED from the channel). Thread-safe.
class PlannerClient {
 public:
  explicit PlannerClient(std::shared_ptr<grpc::Channel> channel, double deadline_seconds = 10.0);

  // `affinity`: the kSessionHeader value (client/call.h) that keeps a search's calls on one
  // planner replica behind a proxy; one value for all the calls of a search. Empty: none on
  // StartSearch, the session id on the others.
  absl::StatusOr<v1::StartSearchResponse> StartSearch(const v1::StartSearchRequest& request,
                                                      const std::string& affinity = "");
  // `sequence`: ObserveRequest.sequence, the measurement's number in the search from 1 (0 =
  // not given), which makes the call safe to retry.
  absl::StatusOr<v1::Guidance> Observe(const std::string& session_id, const Measurement& m,
                                       std::uint32_t sequence = 0,
                                       const std::string& affinity = "");
  absl::StatusOr<v1::EndSearchResponse> EndSearch(const std::string& session_id,
                                                  bool refine_estimate = false,
                                                  const std::string& affinity = "");
  absl::StatusOr<v1::ListPoliciesResponse> ListPolicies();
  absl::StatusOr<v1::ListModelsResponse> ListModels();
  absl::StatusOr<v1::ModelInfo> GetModel(const std::string& name, int version);
  // grpc.health.v1 status of `service` ("" = the whole server): "SERVING", "NOT_SERVING", ...
  absl::StatusOr<std::string> Health(const std::string& service = "");

  v1::SearchPlanner::Stub& planner() { return *planner_; }
  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  double deadline_seconds_;
  std::unique_ptr<v1::SearchPlanner::Stub> planner_;
  std::unique_ptr<v1::ModelRegistry::Stub> registry_;
};

struct RemoteSearchOptions {
  std::string policy;  // Empty: the planner's default.
  std::string model;
  int model_version = 0;
  SearchEnvOptions env;  // The simulated detector's physics and step limit.
  std::uint64_t policy_seed = 1;
  // bayes only: the range of the source's intensity, cps; 0 = the policy's default. The
  // policy plans with it and the planner's estimates keep to it.
  double min_intensity_cps = 0;
  double max_intensity_cps = 0;
  // bayes only: how well env.background_cps is known (StartSearchRequest); 0 = exactly.
  double background_uncertainty = 0;
  bool refine_estimate = true;  // Ask EndSearch for the full ML estimate.
  // How long a search tries to go on when the planner cannot be reached (UNAVAILABLE) or cuts
  // a call off (CANCELLED): it sends the measurement again, numbered so that the planner
  // takes it once, which is all it takes where planner replicas share their sessions
  // (--redis). Where the planner has lost the session (a restart: NOT_FOUND) it starts a new
  // session pinned to the same model version, replays the measurements so far, and goes on
  // with the next answer, which is the one the lost session would have given. 0: such an
  // error ends the search.
  double resume_seconds = 30.0;
};

// Where a remote search's measurements come from: a simulated detector or a real one.
class Detector {
 public:
  virtual ~Detector() = default;
  // The measurement at the start node.
  virtual absl::StatusOr<Measurement> First() = 0;
  // Makes `move`, the planner's, and measures where the detector then stands; nullopt when
  // it has no more measurements (the search ends there).
  virtual absl::StatusOr<std::optional<Measurement>> Next(Move move) = 0;
  // The planner has started the search's first session, pinned to the model version in
  // `started` (resumed sessions run on the same); called before First. An error ends the search.
  virtual absl::Status Started(const v1::StartSearchResponse& /*started*/) {
    return absl::OkStatus();
  }
  // The planner has answered `m`, the last measurement; an error ends the search with it.
  virtual absl::Status Answered(const Measurement& /*m*/) { return absl::OkStatus(); }
};

// What the planner's sessions of one search ended with, whatever its detector.
struct SessionOutcome {
  v1::StartSearchResponse started;  // The last session's (the same model version throughout).
  v1::Guidance last;                // The planner's last answer.
  int resumed = 0;                  // Sessions started again after the planner lost one.
};

// What a search through the planner gave.
struct DetectorSearch : SessionOutcome {
  std::vector<Measurement> path;           // Every measurement sent, the start's first.
  std::optional<SourceEstimate> estimate;  // EndSearch's final estimate, if it gave one.
};

// StartSearch at `start`, one Observe per measurement of `detector` until the planner ends
// the search or the detector has no more, then EndSearch. `on_step` (optional) sees every
// answer with the measurements so far. A session the planner loses is resumed
// (RemoteSearchOptions::resume_seconds), also one lost after the last answer, before EndSearch;
// one lost twice at the same measurement is an error.
// Of options.env only the background and the step limit are used.
absl::StatusOr<DetectorSearch> RunDetectorSearch(
    PlannerClient& client, const Area& area, Cell start, Detector& detector,
    const RemoteSearchOptions& options,
    const std::function<void(const std::vector<Measurement>&, const v1::Guidance&)>& on_step = {});

// A simulated search through the planner.
struct RemoteSearch : SessionOutcome {
  SearchRecord record;          // As radsearch-lab simulate reports it (estimate: the final one).
  bool source_reached = false;  // The planner's own stopping rule fired.
  double final_distance = 0.0;  // Metres from the detector's last node to the true source.
};

// Plays a simulated detector (SearchEnv with `spec`) against the planner: RunDetectorSearch
// until the planner ends the search or the simulator's step limit.
absl::StatusOr<RemoteSearch> RunRemoteSearch(
    PlannerClient& client, const Area& area, const EpisodeSpec& spec,
    const RemoteSearchOptions& options,
    const std::function<void(const std::vector<Measurement>&, const v1::Guidance&)>& on_step = {});

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_PLANNER_CLIENT_H_
