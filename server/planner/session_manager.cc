#include "server/planner/session_manager.h"

#include <malloc.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/number_text.h"
#include "common/status_macros.h"
#include "server/common/log_text.h"
#include "server/common/secure_random.h"
#include "server/planner/session_store.h"

namespace radsearch::planner {

namespace {

// One end of a StartSearch intensity range as the log shows it (0 = the policy's default).
std::string IntensityEnd(double cps) { return cps == 0.0 ? "default" : absl::StrCat(cps); }

absl::Status NoSession(const std::string& id) {
  return absl::NotFoundError(absl::StrCat("no live session '", id, "'"));
}

absl::Status StoreUnreachable(const absl::Status& s) {
  return absl::UnavailableError(absl::StrCat(
      "the planner cannot reach the shared session records (", s.message(), "); try again"));
}

bool SameMeasurement(const Measurement& a, const Measurement& b) {
  return a.position == b.position && a.counts == b.counts && a.dwell_seconds == b.dwell_seconds;
}

// Bytes of randomness in a session id.
constexpr size_t kSessionIdBytes = 16;

}  // namespace

struct SessionManager::Session {
  std::mutex mu;
  std::string id;
  std::string owner;
  std::string policy;
  std::unique_ptr<SearchSession> search;
  std::shared_ptr<const LoadedModel> model;  // Pinned for the session's life.
  bool large = false;                        // Counted in large_live_.
  bool heavy = false;                        // PolicyInfo::heavy_decisions.
  std::int64_t bytes = 0;                    // SearchSession::MostMemoryBytes, reserved.
  Clock::time_point last_active;
  std::optional<Guidance> last;      // The answer to the last measurement.
  std::atomic<bool> dropped{false};  // Out of the map: a caller waiting on `mu` finds it again.
};

SessionManager::SessionManager(Options options, const ModelRegistry* registry)
    : options_(std::move(options)), registry_(registry), grids_(options_.area_cache_size) {
  sweeper_ =
      std::make_unique<server::PeriodicTask>(options_.sweep_seconds, [this] { SweepIdle(); });
}

SessionManager::~SessionManager() { sweeper_.reset(); }

SessionManager::Shard& SessionManager::ShardOf(const std::string& id) {
  return shards_[std::hash<std::string>()(id) % kShards];
}

std::shared_ptr<SessionManager::Session> SessionManager::Find(const std::string& id,
                                                              const std::string& owner) {
  Shard& shard = ShardOf(id);
  std::lock_guard<std::mutex> lock(shard.mu);
  auto it = shard.sessions.find(id);
  if (it == shard.sessions.end() || it->second->owner != owner) return nullptr;
  return it->second;
}

absl::StatusOr<SessionManager::Resolved> SessionManager::Validate(const StartParams& params) const {
  Resolved r;
  r.background_cps =
      params.background_cps == 0.0 ? options_.default_background_cps : params.background_cps;
  if (absl::Status s = CheckBackground(r.background_cps, "background_cps"); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat(s.message(), " (0 = ", ExactText(options_.default_background_cps), " cps)"));
  }
  r.max_steps = params.max_steps == 0 ? options_.default_max_steps : params.max_steps;
  if (r.max_steps < 0 || r.max_steps > options_.max_steps_limit) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_steps must be in 1..", options_.max_steps_limit,
                     " (0 = ", options_.default_max_steps, "), got ", params.max_steps));
  }
  r.policy = params.policy.empty() ? options_.default_policy : params.policy;
  const PolicyRegistry& policies = PolicyRegistry::Global();
  r.info = policies.Find(r.policy);
  if (r.info == nullptr) {
    return absl::NotFoundError(
        absl::StrCat("unknown policy '", r.policy, "'; served policies: ", policies.ServedNames()));
  }
  if (r.info->evaluation_only) {
    return absl::InvalidArgumentError(
        absl::StrCat("policy '", r.policy,
                     "' needs the true source and is for evaluation only; served policies: ",
                     policies.ServedNames()));
  }
  if (!(params.background_uncertainty >= 0.0 && params.background_uncertainty <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("background_uncertainty must be in 0..1 (0 = the background is known), got ",
                     params.background_uncertainty));
  }
  RADSEARCH_RETURN_IF_ERROR(
      policies.CheckBackgroundUncertainty(r.policy, params.background_uncertainty));
  if (!r.info->uses_model && (!params.model.empty() || params.model_version != 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("policy '", r.policy, "' uses no model; leave model empty"));
  }
  if (params.model_version < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("model_version must be >= 0 (0 = the newest), got ", params.model_version));
  }
  return r;
}

absl::StatusOr<std::unique_ptr<Policy>> SessionManager::MakePolicy(
    const StartParams& params, const Resolved& r, std::shared_ptr<const LoadedModel>* model) const {
  PolicyOptions popts;
  if (params.min_intensity_cps != 0.0) popts.min_intensity_cps = params.min_intensity_cps;
  if (params.max_intensity_cps != 0.0) popts.max_intensity_cps = params.max_intensity_cps;
  if (r.info->uses_model) {
    absl::StatusOr<std::shared_ptr<const LoadedModel>> m =
        registry_->Resolve(params.model, params.model_version, params.area);
    if (absl::IsNotFound(m.status())) {
      return absl::NotFoundError(
          absl::StrCat(m.status().message(), "; policy '", r.policy, "' runs a trained model; ",
                       PolicyRegistry::Global().ServedNames(false), " need none"));
    }
    RADSEARCH_RETURN_IF_ERROR(m.status());
    *model = *m;
    popts.network = (*model)->network;
  }
  return PolicyRegistry::Global().Create(r.policy, popts);
}

void SessionManager::Release(const Session& session) {
  live_.fetch_sub(1);
  reserved_bytes_.fetch_sub(session.bytes);
  if (session.large) {
    large_live_.fetch_sub(1);
    trim_wanted_ = true;
  }
}

absl::StatusOr<std::shared_ptr<SessionManager::Session>> SessionManager::Admit(
    std::shared_ptr<Session> session, const std::string& policy, const std::string& id) {
  // Reserve the slots and the memory; a race past a cap is undone here.
  session->large = session->search->policy().KeepsPosterior();
  const std::int64_t reserved = reserved_bytes_.fetch_add(session->bytes);
  if (reserved + session->bytes > options_.max_session_memory_bytes) {
    reserved_bytes_.fetch_sub(session->bytes);
    const auto mib = [](std::int64_t b) { return absl::StrFormat("%.1f MiB", b / 1048576.0); };
    return absl::ResourceExhaustedError(
        absl::StrCat("this '", policy, "' search would hold up to an estimated ",
                     mib(session->bytes), ", and the planner's live sessions hold ", mib(reserved),
                     " of its ", mib(options_.max_session_memory_bytes),
                     " (--max-session-memory); end finished searches, or ask for fewer max_steps"));
  }
  if (session->large && large_live_.fetch_add(1) >= options_.max_large_sessions) {
    large_live_.fetch_sub(1);
    reserved_bytes_.fetch_sub(session->bytes);
    return absl::ResourceExhaustedError(absl::StrCat(
        "the planner holds its maximum of ", options_.max_large_sessions, " live '", policy,
        "' sessions (each keeps a posterior over the source); end finished searches or use "
        "another policy"));
  }
  if (live_.fetch_add(1) >= options_.max_sessions) {
    Release(*session);
    return absl::ResourceExhaustedError(
        absl::StrCat("the planner holds its maximum of ", options_.max_sessions, " live sessions"));
  }
  if (id.empty()) {
    absl::StatusOr<std::string> fresh = server::SecureRandomHex(kSessionIdBytes);
    if (!fresh.ok()) {
      Release(*session);
      return fresh.status();
    }
    session->id = *std::move(fresh);
  } else {
    session->id = id;
  }
  Shard& shard = ShardOf(session->id);
  std::lock_guard<std::mutex> lock(shard.mu);
  auto [it, inserted] = shard.sessions.emplace(session->id, session);
  if (!inserted) Release(*session);  // Rebuilt by another call meanwhile: that one stands.
  return it->second;
}

absl::StatusOr<std::shared_ptr<SessionManager::Session>> SessionManager::Build(
    const StartParams& params, const Resolved& r) {
  auto session = std::make_shared<Session>();
  RADSEARCH_ASSIGN_OR_RETURN(std::unique_ptr<Policy> policy,
                             MakePolicy(params, r, &session->model));
  SearchSessionOptions so;
  so.start = params.start;
  so.background_cps = r.background_cps;
  so.background_uncertainty = params.background_uncertainty;
  so.max_steps = r.max_steps;
  so.seed = params.seed;
  // A told range bounds the planner's estimates too, not only the policy's posterior.
  if (params.min_intensity_cps != 0.0) so.min_intensity_cps = params.min_intensity_cps;
  if (params.max_intensity_cps != 0.0) so.max_intensity_cps = params.max_intensity_cps;
  so.stop_probability = options_.stop_probability;
  so.grid = grids_.For(params.area);
  RADSEARCH_ASSIGN_OR_RETURN(session->search,
                             SearchSession::Create(params.area, std::move(policy), std::move(so)));
  session->last_active = options_.clock();
  session->owner = params.owner;
  session->policy = r.policy;
  session->heavy = r.info->heavy_decisions;
  session->bytes = session->search->MostMemoryBytes();
  return session;
}

absl::StatusOr<StartResult> SessionManager::StartSearch(const StartParams& params) {
  const Area& area = params.area;
  RADSEARCH_ASSIGN_OR_RETURN(const Resolved r, Validate(params));
  if (live_.load() >= options_.max_sessions) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the planner holds its maximum of ", options_.max_sessions,
                     " live sessions; end finished searches with EndSearch"));
  }
  RADSEARCH_ASSIGN_OR_RETURN(std::shared_ptr<Session> session, Build(params, r));
  RADSEARCH_ASSIGN_OR_RETURN(session, Admit(std::move(session), r.policy));
  if (options_.store != nullptr) {
    // The record another replica rebuilds the search from: every default resolved here and
    // the model version pinned, so that it makes the same search whatever its own settings.
    StartParams record = params;
    record.policy = r.policy;
    record.background_cps = r.background_cps;
    record.max_steps = r.max_steps;
    if (session->model) {
      record.model = session->model->version.name;
      record.model_version = session->model->version.version;
    }
    if (absl::Status s = options_.store->Create(session->id, record); !s.ok()) {
      Drop(session);
      return StoreUnreachable(s);
    }
  }

  StartResult result{session->id, r.policy, "", 0};
  if (session->model) {
    result.model = session->model->version.name;
    result.model_version = session->model->version.version;
  }
  const bool intensity_range = params.min_intensity_cps != 0.0 || params.max_intensity_cps != 0.0;
  spdlog::info(
      "session {} started by '{}': policy {}{}{}{}, area {}x{} ({} walls, hash {}), start ({}, "
      "{}), max {} moves, memory up to {:.1f} MiB",
      result.session_id, server::LogSafe(params.owner), r.policy,
      session->model ? absl::StrCat(", model ", result.model, "/", result.model_version) : "",
      intensity_range ? absl::StrCat(", intensity ", IntensityEnd(params.min_intensity_cps), " to ",
                                     IntensityEnd(params.max_intensity_cps), " cps")
                      : "",
      params.background_uncertainty > 0.0
          ? absl::StrCat(", background ", r.background_cps, " cps, log sd ",
                         params.background_uncertainty)
          : "",
      area.width(), area.height(), area.num_walls(), area.Hash(), params.start.x, params.start.y,
      r.max_steps, session->bytes / 1048576.0);
  return result;
}

void SessionManager::Drop(const std::shared_ptr<Session>& session) {
  session->dropped = true;
  Shard& shard = ShardOf(session->id);
  std::lock_guard<std::mutex> lock(shard.mu);
  auto it = shard.sessions.find(session->id);
  if (it != shard.sessions.end() && it->second == session) {
    shard.sessions.erase(it);
    Release(*session);
  }
}

absl::StatusOr<std::shared_ptr<SessionManager::Session>> SessionManager::Rebuild(
    const std::string& id, const std::string& owner) {
  const Clock::time_point began = Clock::now();
  absl::StatusOr<std::optional<SessionRecord>> record = options_.store->Load(id);
  if (!record.ok()) {
    return absl::IsUnavailable(record.status()) ? StoreUnreachable(record.status())
                                                : record.status();
  }
  if (!record->has_value() || (*record)->params.owner != owner) return nullptr;
  const StartParams& params = (*record)->params;
  RADSEARCH_ASSIGN_OR_RETURN(const Resolved r, Validate(params));
  absl::StatusOr<std::shared_ptr<Session>> built = Build(params, r);
  if (absl::IsNotFound(built.status())) {  // The pinned version is not loaded here (yet).
    return absl::UnavailableError(
        absl::StrCat("session '", id, "' runs model ", params.model, "/", params.model_version,
                     ", which this planner does not hold: ", built.status().message()));
  }
  RADSEARCH_RETURN_IF_ERROR(built.status());
  std::shared_ptr<Session> session = *std::move(built);
  const std::vector<Measurement>& measurements = (*record)->measurements;
  for (size_t i = 0; i < measurements.size(); ++i) {
    // The last one's answer, next move included, answers a retried call.
    absl::StatusOr<Guidance> g = i + 1 < measurements.size()
                                     ? session->search->Replay(measurements[i])
                                     : session->search->Observe(measurements[i]);
    if (!g.ok()) {
      return absl::InternalError(absl::StrCat("replaying measurement ", i + 1, " of session '", id,
                                              "' failed: ", g.status().message()));
    }
    session->last = *std::move(g);
  }
  RADSEARCH_ASSIGN_OR_RETURN(session, Admit(std::move(session), r.policy, id));
  ++rebuilt_;
  spdlog::info("session {} rebuilt from its shared record: {} measurements replayed in {:.1f} ms",
               id, measurements.size(),
               std::chrono::duration<double, std::milli>(Clock::now() - began).count());
  return session;
}

absl::StatusOr<GuidanceResult> SessionManager::Observe(const std::string& session_id,
                                                       const std::string& owner,
                                                       const Measurement& m,
                                                       std::uint32_t sequence) {
  std::shared_ptr<Session> s = Find(session_id, owner);
  bool fresh = false;  // Rebuilt from the store's record in this call.
  // At most three passes: as held, and rebuilt once or twice where the record has moved on.
  for (int pass = 0; pass < 3; ++pass) {
    if (!s && options_.store != nullptr) {
      RADSEARCH_ASSIGN_OR_RETURN(s, Rebuild(session_id, owner));
      fresh = true;
    }
    if (!s) return NoSession(session_id);
    std::unique_lock<std::mutex> lock(s->mu);
    if (s->dropped) {  // Dropped while this call waited for it.
      lock.unlock();
      s = Find(session_id, owner);
      continue;
    }
    const std::vector<Measurement>& history = s->search->state().history();
    const std::int64_t taken = static_cast<std::int64_t>(history.size());
    const bool stale_possible = options_.store != nullptr && !fresh;
    if (sequence != 0 && sequence != taken + 1) {
      if (sequence == taken && s->last && SameMeasurement(m, history.back())) return *s->last;
      if (stale_possible) {  // Another replica may have taken more since.
        lock.unlock();
        Drop(s);
        s = nullptr;
        continue;
      }
      return absl::FailedPreconditionError(
          sequence == taken
              ? absl::StrCat("measurement ", sequence, " was taken already with other values")
              : absl::StrCat("measurement ", sequence, " is out of order: the search has taken ",
                             taken, "; send number ", taken + 1));
    }
    absl::StatusOr<Guidance> observed = s->search->Observe(m);
    if (absl::IsFailedPrecondition(observed.status())) {  // The search has ended.
      return absl::FailedPreconditionError(
          absl::StrCat(observed.status().message(), "; call EndSearch"));
    }
    RADSEARCH_ASSIGN_OR_RETURN(Guidance g, std::move(observed));
    if (options_.store != nullptr) {
      absl::StatusOr<SessionStore::Appended> a = options_.store->Append(session_id, taken, m);
      if (!a.ok() || !a->taken) {
        // This copy has taken a measurement the record has not: it is no longer the search.
        lock.unlock();
        Drop(s);
        s = nullptr;
        if (!a.ok()) return StoreUnreachable(a.status());
        if (a->gone) return NoSession(session_id);
        continue;  // The record has moved on: rebuild from it and take the measurement there.
      }
    }
    s->last = g;
    s->last_active = options_.clock();
    if (g.ended()) {
      spdlog::info("session {} search ended after {} moves ({}){}", session_id, g.steps,
                   SearchEndName(g.end),
                   s->search->learns_background()
                       ? absl::StrFormat(", background learned: %.1f cps", g.background_cps)
                       : "");
    }
    return g;
  }
  return absl::AbortedError(absl::StrCat("session '", session_id,
                                         "' kept changing on other planner replicas; try again"));
}

absl::StatusOr<EndResult> SessionManager::EndSearch(const std::string& session_id,
                                                    const std::string& owner, bool refine) {
  if (options_.store != nullptr) {
    // The record is the search: a copy held here that is behind it is rebuilt from it.
    std::shared_ptr<Session> held = Find(session_id, owner);
    absl::StatusOr<std::optional<std::int64_t>> count = options_.store->Count(session_id);
    if (!count.ok()) return StoreUnreachable(count.status());
    if (!count->has_value()) {
      if (held) Drop(held);
      return NoSession(session_id);
    }
    bool current = false;
    if (held) {
      std::lock_guard<std::mutex> lock(held->mu);
      current = !held->dropped &&
                static_cast<std::int64_t>(held->search->state().history().size()) == **count;
    }
    if (!current) {
      if (held) Drop(held);
      RADSEARCH_ASSIGN_OR_RETURN(std::shared_ptr<Session> rebuilt, Rebuild(session_id, owner));
      if (!rebuilt) return NoSession(session_id);
    }
  }
  std::shared_ptr<Session> s;
  {
    Shard& shard = ShardOf(session_id);
    std::lock_guard<std::mutex> lock(shard.mu);
    auto it = shard.sessions.find(session_id);
    if (it == shard.sessions.end() || it->second->owner != owner) return NoSession(session_id);
    s = std::move(it->second);
    shard.sessions.erase(it);
  }
  Release(*s);
  std::lock_guard<std::mutex> lock(s->mu);
  s->dropped = true;
  if (options_.store != nullptr) {
    if (absl::Status d = options_.store->Delete(session_id); !d.ok()) {
      spdlog::warn("session {}: its shared record stays until it expires: {}", session_id,
                   d.ToString());
    }
  }
  EndResult r;
  r.steps = s->search->state().steps();
  r.final_estimate = s->search->FinalEstimate(refine, &r.refined);
  spdlog::info("session {} ended by the client after {} moves{}", session_id, r.steps,
               r.final_estimate && r.final_estimate->has_signal
                   ? absl::StrFormat(", source estimated at (%.2f, %.2f), %.0f cps",
                                     r.final_estimate->position.x, r.final_estimate->position.y,
                                     r.final_estimate->intensity_cps)
                   : "");
  return r;
}

std::map<std::string, int> SessionManager::LiveSessionsByPolicy() {
  std::map<std::string, int> by_policy;
  for (const PolicyInfo& info : PolicyRegistry::Global().List()) {
    if (!info.evaluation_only) by_policy[info.name] = 0;
  }
  for (Shard& shard : shards_) {
    std::lock_guard<std::mutex> lock(shard.mu);
    for (const auto& [id, session] : shard.sessions) ++by_policy[session->policy];
  }
  return by_policy;
}

bool SessionManager::HeavyDecisions(const std::string& session_id) {
  Shard& shard = ShardOf(session_id);
  std::lock_guard<std::mutex> lock(shard.mu);
  auto it = shard.sessions.find(session_id);
  return it != shard.sessions.end() && it->second->heavy;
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
                     options_.idle_timeout_seconds, it->second->search->state().steps());
        Release(*it->second);
        session_lock.unlock();
        it = shard.sessions.erase(it);
        ++freed;
      } else {
        ++it;
      }
    }
  }
  // A large session frees megabytes that malloc keeps for itself unless asked to give them
  // back; asking costs a walk over the heap, so it is done here, once for all that ended.
  if (trim_wanted_.exchange(false)) {
    malloc_trim(0);
    ++memory_trims_;
  }
  return freed;
}

}  // namespace radsearch::planner
