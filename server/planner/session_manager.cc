#include "server/planner/session_manager.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "models/policy/policy_registry.h"

namespace radsearch::planner {

namespace {

// One end of a StartSearch intensity range as the log shows it (0 = the policy's default).
std::string IntensityEnd(double cps) { return cps == 0.0 ? "default" : absl::StrCat(cps); }

}  // namespace

struct SessionManager::Session {
  Session(const Area& area) : state(area) {}
  std::mutex mu;
  std::string id;
  SearchState state;
  Cell start;
  std::unique_ptr<Policy> policy;
  std::shared_ptr<const LoadedModel> model;  // Pinned for the session's life.
  std::shared_ptr<const CandidateGrid> grid;
  RunningEstimatorOptions estimator;
  std::optional<RunningEstimate> last_running;  // Of the latest Observe.
  std::unique_ptr<float[]> warm;                // Per candidate: the last profile intensity.
  int max_steps = 0;
  bool large = false;  // Counted in large_live_.
  bool ended = false;
  Clock::time_point last_active;
};

SessionManager::SessionManager(Options options, const ModelRegistry* registry)
    : options_(std::move(options)), registry_(registry) {
  std::uint64_t seed = options_.id_seed;
  if (seed == 0)
    seed = (static_cast<std::uint64_t>(std::random_device()()) << 32) ^ std::random_device()();
  id_rng_.seed(seed);
  sweeper_ =
      std::make_unique<server::PeriodicTask>(options_.sweep_seconds, [this] { SweepIdle(); });
}

SessionManager::~SessionManager() { sweeper_.reset(); }

SessionManager::Shard& SessionManager::ShardOf(const std::string& id) {
  return shards_[std::hash<std::string>()(id) % kShards];
}

std::shared_ptr<SessionManager::Session> SessionManager::Find(const std::string& id) {
  Shard& shard = ShardOf(id);
  std::lock_guard<std::mutex> lock(shard.mu);
  auto it = shard.sessions.find(id);
  return it == shard.sessions.end() ? nullptr : it->second;
}

std::string SessionManager::NewId() {
  std::lock_guard<std::mutex> lock(id_mu_);
  return absl::StrFormat("%016x%016x", id_rng_(), id_rng_());
}

std::shared_ptr<const CandidateGrid> SessionManager::GridFor(const Area& area) {
  const std::string hash = area.Hash();
  std::lock_guard<std::mutex> lock(grid_mu_);
  auto& [grid, used] = grids_[hash];
  used = ++grid_clock_;
  if (grid) return grid;
  grid = std::make_shared<const CandidateGrid>(area);
  std::shared_ptr<const CandidateGrid> result = grid;
  // Evict the least recently used areas beyond the cache size (sessions keep their own).
  while (static_cast<int>(grids_.size()) > std::max(1, options_.area_cache_size)) {
    auto oldest = grids_.begin();
    for (auto it = grids_.begin(); it != grids_.end(); ++it) {
      if (it->second.second < oldest->second.second) oldest = it;
    }
    grids_.erase(oldest);
  }
  return result;
}

absl::StatusOr<StartResult> SessionManager::StartSearch(const StartParams& params) {
  const Area& area = params.area;
  if (!area.IsFree(params.start)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "start (", params.start.x, ", ", params.start.y, ") ",
        area.InBounds(params.start)
            ? "is a wall"
            : absl::StrCat("lies off the ", area.width(), " x ", area.height(), " area")));
  }
  const double background =
      params.background_cps == 0.0 ? options_.default_background_cps : params.background_cps;
  if (!std::isfinite(background) || background <= 0.0 || background > kMaxCountRateCps) {
    return absl::InvalidArgumentError(absl::StrCat(
        "background_cps must be > 0 and at most ", kMaxCountRateCps,
        " (0 = ", options_.default_background_cps, " cps), got ", params.background_cps));
  }
  const int max_steps = params.max_steps == 0 ? options_.default_max_steps : params.max_steps;
  if (max_steps < 0 || max_steps > options_.max_steps_limit) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_steps must be in 1..", options_.max_steps_limit,
                     " (0 = ", options_.default_max_steps, "), got ", params.max_steps));
  }
  const std::string policy_name = params.policy.empty() ? options_.default_policy : params.policy;
  const PolicyRegistry& policies = PolicyRegistry::Global();
  const PolicyInfo* info = policies.Find(policy_name);
  if (info == nullptr || info->evaluation_only) {
    const std::string names = policies.ServedNames();
    if (info) {
      return absl::InvalidArgumentError(absl::StrCat("policy '", policy_name,
                                                     "' needs the true source and is for "
                                                     "evaluation only; served policies: ",
                                                     names));
    }
    return absl::NotFoundError(
        absl::StrCat("unknown policy '", policy_name, "'; served policies: ", names));
  }
  if (!(params.background_uncertainty >= 0.0 && params.background_uncertainty <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("background_uncertainty must be in 0..1 (0 = the background is known), got ",
                     params.background_uncertainty));
  }
  if (absl::Status s =
          policies.CheckBackgroundUncertainty(policy_name, params.background_uncertainty);
      !s.ok()) {
    return s;
  }
  if (!info->uses_model && (!params.model.empty() || params.model_version != 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("policy '", policy_name, "' uses no model; leave model empty"));
  }
  if (params.model_version < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("model_version must be >= 0 (0 = the newest), got ", params.model_version));
  }

  if (live_.load() >= options_.max_sessions) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the planner holds its maximum of ", options_.max_sessions,
                     " live sessions; end finished searches with EndSearch"));
  }

  auto session = std::make_shared<Session>(area);
  PolicyOptions popts;
  if (params.min_intensity_cps != 0.0) popts.min_intensity_cps = params.min_intensity_cps;
  if (params.max_intensity_cps != 0.0) popts.max_intensity_cps = params.max_intensity_cps;
  if (info->uses_model) {
    absl::StatusOr<std::shared_ptr<const LoadedModel>> model =
        registry_->Resolve(params.model, params.model_version, area);
    if (absl::IsNotFound(model.status())) {
      return absl::NotFoundError(absl::StrCat(model.status().message(), "; policy '", policy_name,
                                              "' runs a trained model; ",
                                              policies.ServedNames(false), " need none"));
    }
    if (!model.ok()) return model.status();
    session->model = *model;
    popts.network = session->model->network;
  }
  absl::StatusOr<std::unique_ptr<Policy>> policy = policies.Create(policy_name, popts);
  if (!policy.ok()) return policy.status();
  SearchSetup setup;
  setup.start = params.start;
  setup.seed = params.seed;
  setup.background_cps = background;
  setup.background_uncertainty = params.background_uncertainty;
  if (absl::Status s = (*policy)->Reset(area, setup); !s.ok()) return s;

  session->policy = *std::move(policy);
  session->start = params.start;
  session->grid = GridFor(area);
  session->warm = std::make_unique<float[]>(static_cast<size_t>(session->grid->num_candidates()));
  session->estimator.background_cps = background;
  // A told range bounds the planner's estimates too, not only the policy's posterior.
  if (popts.min_intensity_cps) session->estimator.min_intensity_cps = *popts.min_intensity_cps;
  if (popts.max_intensity_cps) session->estimator.max_intensity_cps = *popts.max_intensity_cps;
  session->max_steps = max_steps;
  session->last_active = options_.clock();

  // Reserve the slots; a race past a cap is undone here.
  session->large = session->policy->KeepsPosterior();
  if (session->large && large_live_.fetch_add(1) >= options_.max_large_sessions) {
    large_live_.fetch_sub(1);
    return absl::ResourceExhaustedError(absl::StrCat(
        "the planner holds its maximum of ", options_.max_large_sessions, " live '", policy_name,
        "' sessions (each keeps a posterior over the source); end finished searches or use "
        "another policy"));
  }
  if (live_.fetch_add(1) >= options_.max_sessions) {
    live_.fetch_sub(1);
    if (session->large) large_live_.fetch_sub(1);
    return absl::ResourceExhaustedError(
        absl::StrCat("the planner holds its maximum of ", options_.max_sessions, " live sessions"));
  }
  session->id = NewId();
  {
    Shard& shard = ShardOf(session->id);
    std::lock_guard<std::mutex> lock(shard.mu);
    shard.sessions[session->id] = session;
  }
  StartResult result{session->id, policy_name, "", 0};
  if (session->model) {
    result.model = session->model->version.name;
    result.model_version = session->model->version.version;
  }
  const bool intensity_range = popts.min_intensity_cps || popts.max_intensity_cps;
  spdlog::info(
      "session {} started: policy {}{}{}{}, area {}x{} ({} walls, hash {}), start ({}, {})",
      result.session_id, policy_name,
      session->model ? absl::StrCat(", model ", result.model, "/", result.model_version) : "",
      intensity_range ? absl::StrCat(", intensity ", IntensityEnd(params.min_intensity_cps), " to ",
                                     IntensityEnd(params.max_intensity_cps), " cps")
                      : "",
      params.background_uncertainty > 0.0
          ? absl::StrCat(", background ", background, " cps, log sd ",
                         params.background_uncertainty)
          : "",
      area.width(), area.height(), area.num_walls(), area.Hash(), params.start.x, params.start.y);
  return result;
}

absl::StatusOr<GuidanceResult> SessionManager::Observe(const std::string& session_id,
                                                       const Measurement& m) {
  std::shared_ptr<Session> s = Find(session_id);
  if (!s) return absl::NotFoundError(absl::StrCat("no live session '", session_id, "'"));
  std::lock_guard<std::mutex> lock(s->mu);
  if (s->ended) {
    return absl::FailedPreconditionError(
        absl::StrCat("the search has ended after ", s->state.steps(), " moves; call EndSearch"));
  }
  if (!s->state.started() && !(m.position == s->start)) {
    return absl::InvalidArgumentError(
        absl::StrCat("the first measurement must be at the start node (", s->start.x, ", ",
                     s->start.y, "), not (", m.position.x, ", ", m.position.y, ")"));
  }
  if (absl::Status st = s->state.Observe(m); !st.ok()) return st;
  s->last_active = options_.clock();

  GuidanceResult g;
  // A background told only roughly: the estimates take the one the policy has learned.
  const std::optional<double> learned = s->policy->LearnedBackground(s->state);
  if (learned) s->estimator.background_cps = *learned;
  g.background_cps = s->estimator.background_cps;
  const RunningEstimate running = EstimateRunning(*s->grid, s->state, s->estimator, s->warm.get());
  g.estimate = running.estimate;
  s->last_running = running;
  g.source_probability = running.probability_near_detector;
  g.source_reached = g.source_probability >= options_.stop_probability;
  g.steps = s->state.steps();
  if (!g.source_reached && g.steps < s->max_steps) g.next_move = s->policy->NextMove(s->state);
  g.ended = !g.next_move.has_value();
  if (g.ended) {
    s->ended = true;
    spdlog::info("session {} search ended after {} moves ({}){}", session_id, g.steps,
                 g.source_reached          ? "source reached"
                 : g.steps >= s->max_steps ? "step limit"
                                           : "the policy has finished",
                 learned ? absl::StrFormat(", background learned: %.1f cps", *learned) : "");
  }
  return g;
}

absl::StatusOr<EndResult> SessionManager::EndSearch(const std::string& session_id, bool refine) {
  std::shared_ptr<Session> s;
  {
    Shard& shard = ShardOf(session_id);
    std::lock_guard<std::mutex> lock(shard.mu);
    auto it = shard.sessions.find(session_id);
    if (it == shard.sessions.end()) {
      return absl::NotFoundError(absl::StrCat("no live session '", session_id, "'"));
    }
    s = std::move(it->second);
    shard.sessions.erase(it);
  }
  live_.fetch_sub(1);
  if (s->large) large_live_.fetch_sub(1);
  std::lock_guard<std::mutex> lock(s->mu);
  EndResult r;
  r.steps = s->state.steps();
  if (s->last_running) r.final_estimate = s->last_running->estimate;
  if (refine && s->state.started()) {
    const RunningEstimate* last = s->last_running ? &*s->last_running : nullptr;
    absl::StatusOr<SourceEstimate> e =
        RefineEstimate(s->state.area(), s->state.history(), s->estimator, last);
    if (e.ok()) {
      r.final_estimate = *e;
      r.refined = true;
    }
  }
  spdlog::info("session {} ended by the client after {} moves{}", session_id, r.steps,
               r.final_estimate && r.final_estimate->has_signal
                   ? absl::StrFormat(", source estimated at (%.2f, %.2f), %.0f cps",
                                     r.final_estimate->position.x, r.final_estimate->position.y,
                                     r.final_estimate->intensity_cps)
                   : "");
  return r;
}

int SessionManager::SweepIdle() {
  const Clock::time_point now = options_.clock();
  const auto timeout = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.idle_timeout_seconds));
  int freed = 0;
  for (Shard& shard : shards_) {
    std::lock_guard<std::mutex> lock(shard.mu);
    for (auto it = shard.sessions.begin(); it != shard.sessions.end();) {
      // A session busy in a call is not idle.
      std::unique_lock<std::mutex> session_lock(it->second->mu, std::try_to_lock);
      if (session_lock.owns_lock() && now - it->second->last_active > timeout) {
        spdlog::info("session {} freed after {:.0f} s idle ({} moves)", it->first,
                     options_.idle_timeout_seconds, it->second->state.steps());
        const bool large = it->second->large;
        session_lock.unlock();
        it = shard.sessions.erase(it);
        live_.fetch_sub(1);
        if (large) large_live_.fetch_sub(1);
        ++freed;
      } else {
        ++it;
      }
    }
  }
  return freed;
}

}  // namespace radsearch::planner
