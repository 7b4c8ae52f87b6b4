// Live searches: one SearchSession per detector (models/session, the object the lab and
// the experiments drive too), with the caps on how many are held and the idle sweep. Knows
// nothing of gRPC.
#ifndef RADSEARCH_SERVER_PLANNER_SESSION_MANAGER_H_
#define RADSEARCH_SERVER_PLANNER_SESSION_MANAGER_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/status/statusor.h"
#include "models/policy/policy_registry.h"
#include "models/session/candidate_grid_cache.h"
#include "models/session/search_session.h"
#include "server/common/periodic_task.h"
#include "server/planner/model_registry.h"

namespace radsearch::planner {

class SessionStore;

using Clock = std::chrono::steady_clock;

struct StartParams {
  // The identity starting the search (server/common/auth.h); only it may observe or end it.
  std::string owner;
  Area area = Area::Empty(10, 10);
  Cell start;
  std::string policy;         // Empty: SessionManager::Options::default_policy.
  std::string model;          // Models: empty = ModelRegistry::Resolve's choice.
  int model_version = 0;      // 0 = newest.
  double background_cps = 0;  // 0 = Options::default_background_cps.
  int max_steps = 0;          // 0 = Options::default_max_steps.
  std::uint64_t seed = 0;
  // bayes only: the range of the source's intensity, cps; 0 = the policy's default. The
  // policy plans with it and the planner's estimates keep to it.
  double min_intensity_cps = 0;
  double max_intensity_cps = 0;
  // Policies that learn the background (bayes): the standard deviation of log b about the
  // log of the background, 0..1; 0 = known exactly.
  double background_uncertainty = 0;
};

struct StartResult {
  std::string session_id;
  std::string policy;
  std::string model;  // Empty for policies without a model.
  int model_version = 0;
};

using GuidanceResult = Guidance;

struct EndResult {
  int steps = 0;
  std::optional<SourceEstimate> final_estimate;  // Unset before any measurement.
  bool refined = false;                          // final_estimate is the full ML estimate.
};

class SessionManager {
 public:
  struct Options {
    int max_sessions = 10000;  // Live sessions; more: RESOURCE_EXHAUSTED.
    // Of them, sessions that keep a posterior over the source (Policy::KeepsPosterior: bayes,
    // up to ~7.4 MiB on 10 x 10 and ~28 MiB on 64 x 64; dqn with a model that reads the source
    // plane, up to ~1.1 MiB on 10 x 10).
    int max_large_sessions = 256;
    // What the live sessions may hold together, by SearchSession::MostMemoryBytes (each
    // search's most, from its policy, area and max_steps); a search that would
    // pass it is refused with RESOURCE_EXHAUSTED naming the numbers.
    std::int64_t max_session_memory_bytes = std::int64_t{4} << 30;
    double idle_timeout_seconds = 600.0;  // A session untouched this long is freed.
    std::string default_policy = "dqn";
    double default_background_cps = 25.0;
    int default_max_steps = 100;
    int max_steps_limit = 100000;  // Largest max_steps a request may ask for.
    // The stopping rule's probability (SearchSessionOptions::stop_probability).
    double stop_probability = kDefaultStopProbability;
    // Sweep for idle sessions this often on a background thread; 0 = only SweepIdle().
    double sweep_seconds = 1.0;
    std::function<Clock::time_point()> clock = [] { return Clock::now(); };
    // Candidate grids (the running estimate's kernels) of this many recent areas are kept
    // after their last session ends, so that the next search there starts warm.
    int area_cache_size = 64;
    // Where the records of the live searches are shared with other planner replicas
    // (session_store.h, on Redis); must outlive the manager. Null: they live in this process
    // only. With a store, a session this planner does not hold (another replica started it,
    // or this one restarted) is rebuilt from its record by replaying its measurements, and a
    // held copy that another replica has moved on from is rebuilt the same way.
    SessionStore* store = nullptr;
  };

  // `registry` must outlive the manager.
  SessionManager(Options options, const ModelRegistry* registry);
  ~SessionManager();

  // Validates the request, pins a model version and creates the session.
  // INVALID_ARGUMENT (bad area, start not free, bad numbers, evaluation-only policy),
  // NOT_FOUND (policy, model or version), RESOURCE_EXHAUSTED (max_sessions reached).
  absl::StatusOr<StartResult> StartSearch(const StartParams& params);

  // Takes the next measurement and answers with the next move. The first is taken at the
  // start node, each later one at the node of the previous one (a move that failed) or a
  // free neighbour of it. NOT_FOUND (unknown session, or one that `owner` did not start:
  // the same answer, so that ids cannot be probed), INVALID_ARGUMENT (the measurement;
  // nothing changes), FAILED_PRECONDITION (the search has ended).
  // `sequence`, when not 0, is the measurement's number in the search, from 1: the one
  // taken last is answered again with its guidance (a retried call), and one out of order
  // is FAILED_PRECONDITION naming the number expected. With a store: UNAVAILABLE when it
  // cannot be reached (nothing changes; the call may be retried).
  absl::StatusOr<GuidanceResult> Observe(const std::string& session_id, const std::string& owner,
                                         const Measurement& m, std::uint32_t sequence = 0);

  // Frees the session and returns its final estimate (SearchSession::FinalEstimate).
  // NOT_FOUND as Observe's.
  absl::StatusOr<EndResult> EndSearch(const std::string& session_id, const std::string& owner,
                                      bool refine = false);

  // Whether the session's decisions are heavy (PolicyInfo::heavy_decisions: bayes). False
  // for an unknown id.
  bool HeavyDecisions(const std::string& session_id);

  // Frees sessions idle for longer than the timeout, and returns the memory of the large
  // sessions that ended since the last sweep to the system (malloc_trim); returns how many
  // sessions it freed.
  int SweepIdle();
  // How many sweeps gave memory back.
  std::int64_t memory_trims() const { return memory_trims_.load(); }

  int live_sessions() const { return live_.load(); }
  // The live sessions by policy name, every served policy named.
  std::map<std::string, int> LiveSessionsByPolicy();
  // Sessions rebuilt from the store's records since the start.
  std::int64_t rebuilt_sessions() const { return rebuilt_.load(); }
  // The live sessions' SearchSession::MostMemoryBytes, together.
  std::int64_t reserved_bytes() const { return reserved_bytes_.load(); }

  // Thread-safe: every method may be called from any thread; calls on one session are
  // serialised by its own lock, calls on different sessions run in parallel.

 private:
  struct Session;
  // What StartSearch settles before it builds anything.
  struct Resolved {
    std::string policy;
    const PolicyInfo* info = nullptr;
    double background_cps = 0.0;
    int max_steps = 0;
  };
  absl::StatusOr<Resolved> Validate(const StartParams& params) const;
  // The policy of a validated request, with its pinned model (null for policies without one).
  absl::StatusOr<std::unique_ptr<Policy>> MakePolicy(
      const StartParams& params, const Resolved& r,
      std::shared_ptr<const LoadedModel>* model) const;
  // Counts `session` in the caps and files it under a new id (128 bits from a cryptographic
  // source); RESOURCE_EXHAUSTED past a cap.
  // With a non-empty `id`, files it under that one (a rebuilt session) unless a session is
  // filed there already, which is then returned instead.
  absl::StatusOr<std::shared_ptr<Session>> Admit(std::shared_ptr<Session> session,
                                                 const std::string& policy,
                                                 const std::string& id = "");
  // A new session for validated params, not yet admitted.
  absl::StatusOr<std::shared_ptr<Session>> Build(const StartParams& params, const Resolved& r);
  // The session `id` of `owner` rebuilt from the store's record and admitted; null when the
  // store holds no such session (or another identity's).
  absl::StatusOr<std::shared_ptr<Session>> Rebuild(const std::string& id, const std::string& owner);
  // Takes `session` out of the map (if it is still filed there) and out of the caps.
  void Drop(const std::shared_ptr<Session>& session);
  struct Shard {
    std::mutex mu;
    std::unordered_map<std::string, std::shared_ptr<Session>> sessions;
  };
  static constexpr int kShards = 16;

  Shard& ShardOf(const std::string& id);
  // The session `id` when `owner` started it, else null.
  std::shared_ptr<Session> Find(const std::string& id, const std::string& owner);
  // Takes a session that has left the map out of the caps and the memory budget.
  void Release(const Session& session);

  Options options_;
  const ModelRegistry* registry_;
  Shard shards_[kShards];
  std::atomic<int> live_{0};
  std::atomic<int> large_live_{0};
  std::atomic<std::int64_t> reserved_bytes_{0};
  std::atomic<bool> trim_wanted_{false};  // A large session ended since the last sweep.
  std::atomic<std::int64_t> memory_trims_{0};
  std::atomic<std::int64_t> rebuilt_{0};
  CandidateGridCache grids_;
  std::unique_ptr<server::PeriodicTask> sweeper_;  // Last: stops first.
};

}  // namespace radsearch::planner

#endif  // RADSEARCH_SERVER_PLANNER_SESSION_MANAGER_H_
