#include "models/rl/double_dqn_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "models/eval/search_runner.h"
#include "models/nn/binary_io.h"
#include "models/nn/model_file.h"
#include "models/policy/dqn_policy.h"

namespace radsearch::rl {
namespace {

constexpr char kCheckpointMagic[4] = {'R', 'S', 'C', 'K'};
constexpr std::uint32_t kCheckpointVersion = 1;
constexpr std::uint64_t kValidationSeed =
    0x5eedULL;  // Fixed: every run validates on the same work.

std::string CurvePath(const std::string& dir) {
  return (std::filesystem::path(dir) / "curve.csv").string();
}
std::string CheckpointPath(const std::string& dir) {
  return (std::filesystem::path(dir) / "checkpoint.bin").string();
}
std::string InDir(const std::string& dir, const char* name) {
  return (std::filesystem::path(dir) / name).string();
}

nlohmann::json ConfigWithoutEpisodes(const TrainConfig& c) {
  nlohmann::json j = c.ToJson();
  j.erase("episodes");
  j.erase("threads");
  return j;
}

}  // namespace

absl::StatusOr<std::unique_ptr<DoubleDqnTrainer>> DoubleDqnTrainer::Create(Options options) {
  if (absl::Status s = options.config.Validate(); !s.ok()) return s;
  if (options.out_dir.empty()) return absl::InvalidArgumentError("an output folder is needed");
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec)
    return absl::InternalError(absl::StrCat("cannot create ", options.out_dir, ": ", ec.message()));
  nn::QNetwork online = *nn::QNetwork::Create(options.config.network);
  if (options.base) {
    if (!(options.base->spec() == options.config.network)) {
      return absl::InvalidArgumentError(
          absl::StrCat("the base model's architecture ", options.base->spec().ToString(),
                       " differs from the config's ", options.config.network.ToString()));
    }
    online = *options.base;
  } else {
    online.Init(DeriveSeed(options.config.seed, 0x1417));
  }
  std::unique_ptr<DoubleDqnTrainer> t(new DoubleDqnTrainer(std::move(options), std::move(online)));
  if (t->options_.resume) {
    if (absl::Status s = t->LoadCheckpoint(); !s.ok()) return s;
  }
  return t;
}

DoubleDqnTrainer::DoubleDqnTrainer(Options options, nn::QNetwork online)
    : options_(std::move(options)),
      config_(options_.config),
      online_(std::move(online)),
      target_(online_),
      adam_(online_.param_count(),
            {config_.learning_rate, config_.adam_beta1, config_.adam_beta2, config_.adam_epsilon}),
      epsilon_(config_.epsilon_start, config_.epsilon_end, config_.epsilon_decay_steps),
      replay_(config_.replay_capacity, WithSourcePlane() ? config_.network.max_area_width() *
                                                               config_.network.max_area_height()
                                                         : 0),
      pool_(config_.threads),
      workers_(config_.threads),
      act_input_(online_.input_size()) {
  scenarios_ = options_.scenarios;
  if (!scenarios_) {
    scenarios_ =
        std::make_shared<MixedScenarios>(config_.scenario, config_.layouts, config_.layout_share);
  }
  for (Worker& w : workers_) {
    w.grads.assign(online_.param_count(), 0.0f);
    w.scratch = std::make_unique<SearchState>(Area::Empty(2, 2));
  }
  progress_.total_episodes = config_.episodes;
}

void DoubleDqnTrainer::AllowedMoves(const float* input, int width, int height,
                                    unsigned char* allowed) {
  int at = -1;
  for (int i = 0; i < width * height; ++i) {
    if (input[i] == SearchState::kDetectorValue) {
      at = i;
      break;
    }
  }
  const int step[kNumMoves] = {width, -width, -1, 1};  // up, down, left, right
  for (int a = 0; a < kNumMoves; ++a) {
    const int n = at + step[a];
    allowed[a] =
        (at >= 0 && n >= 0 && n < width * height && input[n] == SearchState::kFreeValue) ? 1 : 0;
  }
}

void DoubleDqnTrainer::DoubleDqnTargets(const float* online_next_q, const float* target_next_q,
                                        const float* returns, const float* discounts,
                                        const unsigned char* allowed, int batch, float* targets) {
  for (int i = 0; i < batch; ++i) {
    const float* q = online_next_q + i * kNumMoves;
    int best = -1;
    for (int a = 0; a < kNumMoves; ++a) {
      if (allowed && !allowed[i * kNumMoves + a]) continue;
      if (best < 0 || q[a] > q[best]) best = a;
    }
    if (best < 0) best = 0;
    targets[i] = returns[i] + discounts[i] * target_next_q[i * kNumMoves + best];
  }
}

float DoubleDqnTrainer::Learn(const ReplayBuffer* replay,
                              const std::vector<std::int64_t>* records) {
  const int b = batch_.size;
  const int parts = std::min(pool_.size(), b);
  const int in = online_.input_size();
  const NetworkInputShape shape = InputShape();
  const float delta = config_.huber_delta;
  pool_.Run([&](int w) {
    Worker& wk = workers_[w];
    std::fill(wk.grads.begin(), wk.grads.end(), 0.0f);
    wk.loss = 0.0;
    if (w >= parts) return;
    const int lo = b * w / parts;
    const int hi = b * (w + 1) / parts;
    const int n = hi - lo;
    if (records) {
      replay->Write(*records, lo, hi, config_.n_step, config_.gamma, shape, wk.scratch.get(),
                    &batch_);
    }
    const float* next = batch_.next_states.data() + static_cast<size_t>(lo) * in;
    const float* qn_online = online_.Forward(next, n, &wk.next_online);
    const float* qn_target = target_.Forward(next, n, &wk.next_target);
    wk.allowed.assign(static_cast<size_t>(n) * kNumMoves, 1);
    if (config_.mask_invalid_moves) {
      for (int i = 0; i < n; ++i)
        AllowedMoves(next + static_cast<size_t>(i) * in, shape.width, shape.height,
                     &wk.allowed[i * kNumMoves]);
    }
    wk.targets.resize(n);
    DoubleDqnTargets(qn_online, qn_target, batch_.returns.data() + lo, batch_.discounts.data() + lo,
                     wk.allowed.data(), n, wk.targets.data());
    const float* q =
        online_.Forward(batch_.states.data() + static_cast<size_t>(lo) * in, n, &wk.current);
    wk.dq.assign(static_cast<size_t>(n) * kNumMoves, 0.0f);
    for (int i = 0; i < n; ++i) {
      const int a = batch_.actions[lo + i];
      const float err = q[i * kNumMoves + a] - wk.targets[i];
      const float abs_err = std::abs(err);
      wk.loss += abs_err <= delta ? 0.5 * err * err : delta * (abs_err - 0.5 * delta);
      wk.dq[i * kNumMoves + a] = std::clamp(err, -delta, delta) / static_cast<float>(b);
    }
    online_.Backward(wk.dq.data(), &wk.current, wk.grads.data());
  });
  nn::FloatVector& grads = workers_[0].grads;
  double loss = workers_[0].loss;
  for (int w = 1; w < parts; ++w) {
    const nn::FloatVector& g = workers_[w].grads;
    for (size_t i = 0; i < grads.size(); ++i) grads[i] += g[i];
    loss += workers_[w].loss;
  }
  online_.AddL2Gradient(config_.l2_scale, grads.data());
  adam_.Step(online_.params().data(), grads.data());
  ++progress_.updates;
  return static_cast<float>(loss / std::max(b, 1));
}

float DoubleDqnTrainer::Update(const TransitionBatch& batch) {
  batch_ = batch;
  return Learn(nullptr, nullptr);
}

std::optional<float> DoubleDqnTrainer::UpdateFromReplay(const ReplayBuffer& replay, Rng& rng) {
  replay.SampleRecords(rng, config_.batch_size, &records_);
  if (static_cast<int>(records_.size()) != config_.batch_size) return std::nullopt;
  ReplayBuffer::Resize(config_.batch_size, online_.input_size(), &batch_);
  return Learn(&replay, &records_);
}

const std::uint8_t* DoubleDqnTrainer::SourceValues(SourcePlane* plane,
                                                   const SearchState& state) const {
  if (!WithSourcePlane()) return nullptr;
  plane->CatchUp(state);
  return plane->Values().data();
}

int DoubleDqnTrainer::Act(const SearchState& state, const std::uint8_t* source, double epsilon,
                          Rng& rng) const {
  unsigned char allowed[kNumMoves] = {1, 1, 1, 1};
  if (config_.mask_invalid_moves) {
    for (int a = 0; a < kNumMoves; ++a) {
      allowed[a] = state.area().IsFree(Neighbor(state.position(), static_cast<Move>(a))) ? 1 : 0;
    }
  }
  if (UniformReal(rng, 0.0, 1.0) < epsilon) {
    int choices[kNumMoves];
    int n = 0;
    for (int a = 0; a < kNumMoves; ++a) {
      if (allowed[a]) choices[n++] = a;
    }
    return n > 0 ? choices[UniformInt(rng, 0, n - 1)] : UniformInt(rng, 0, kNumMoves - 1);
  }
  WriteNetworkInput(state, source, InputShape(), act_input_.data());
  const float* q = online_.Forward(act_input_.data(), 1, &act_ws_);
  return config_.mask_invalid_moves ? MaskedArgmax(q, state.area(), state.position())
                                    : static_cast<int>(std::max_element(q, q + kNumMoves) - q);
}

EvalStats DoubleDqnTrainer::EvaluateEpsilon(std::uint64_t seed) const {
  EvalStats stats;
  stats.min_reward = std::numeric_limits<double>::infinity();
  stats.max_reward = -std::numeric_limits<double>::infinity();
  SearchEnv env(config_.EnvOptions());
  SearchState state(Area::Empty(2, 2));
  SourcePlane plane;
  Rng rng = MakeRng(seed, 0xe5);
  for (int k = 0; k < config_.eval_episodes; ++k) {
    const Scenario sc = scenarios_->Generate(DeriveSeed(seed, k));
    if (!env.Reset(sc.area, sc.spec).ok()) continue;
    state.Reset(sc.area);
    if (WithSourcePlane()) plane.Reset(sc.area, config_.background_cps);
    (void)state.Observe(env.first_measurement());
    double reward = 0.0;
    while (!env.done()) {
      const std::uint8_t* source = SourceValues(&plane, state);
      const StepResult r =
          env.Step(static_cast<Move>(Act(state, source, config_.eval_epsilon, rng)));
      (void)state.Observe(r.measurement);
      reward += r.reward;
    }
    stats.mean_reward += reward;
    stats.min_reward = std::min(stats.min_reward, reward);
    stats.max_reward = std::max(stats.max_reward, reward);
  }
  if (config_.eval_episodes > 0) stats.mean_reward /= config_.eval_episodes;
  return stats;
}

ValidationStats DoubleDqnTrainer::Validate() const {
  auto snapshot = std::make_shared<const nn::QNetwork>(online_);
  DqnPolicy policy(snapshot);
  SearchOptions options;
  options.estimate = false;
  options.env = config_.EnvOptions();
  options.grids = std::make_shared<CandidateGridCache>();
  std::vector<const ScenarioGenerator*> sets = {scenarios_.get()};
  // The paper's test areas at a weaker source, when the network takes 10 x 10 areas.
  const TestScenarios empty(Area::Empty(10, 10), {0, 0}, config_.validation_intensity_cps);
  const TestScenarios one_wall(OneWallArea(), {0, 0}, config_.validation_intensity_cps);
  if (config_.network.input_width >= 12 && config_.network.input_height >= 12) {
    sets.push_back(&empty);
    sets.push_back(&one_wall);
  }
  ValidationStats v;
  int found = 0;
  for (size_t s = 0; s < sets.size(); ++s) {
    for (int k = 0; k < config_.validation_searches; ++k) {
      const std::uint64_t seed = DeriveSeed(kValidationSeed + s, k);
      const Scenario sc = sets[s]->Generate(seed);
      absl::StatusOr<SearchRecord> r = RunSearch(sc.area, sc.spec, policy, seed, options);
      if (!r.ok()) continue;
      ++v.searches;
      v.mean_steps += r->search_time();
      v.mean_oracle_steps += r->oracle_steps;
      found += r->found ? 1 : 0;
    }
  }
  if (v.searches > 0) {
    v.mean_steps /= v.searches;
    v.mean_oracle_steps /= v.searches;
    v.failure_rate = 1.0 - static_cast<double>(found) / v.searches;
  }
  return v;
}

namespace {

// A checkpoint's bytes after the magic and before the checksum, once both check out.
absl::StatusOr<std::string_view> CheckpointBody(const std::string& bytes, const std::string& path) {
  auto bad = [&](const std::string& why) {
    return absl::DataLossError(absl::StrCat("checkpoint ", path, ": ", why));
  };
  if (bytes.size() < 16 || bytes.compare(0, 4, kCheckpointMagic, 4) != 0)
    return bad("not a checkpoint");
  const std::string_view body(bytes.data(), bytes.size() - 8);
  std::uint64_t stored_sum = 0;
  std::memcpy(&stored_sum, bytes.data() + bytes.size() - 8, 8);
  if (stored_sum != nn::Checksum64(body)) return bad("checksum mismatch (corrupt)");
  return body.substr(4);
}

}  // namespace

absl::StatusOr<std::int64_t> CheckpointEpisode(const std::string& out_dir) {
  const std::string path = CheckpointPath(out_dir);
  absl::StatusOr<std::string> bytes = nn::ReadFile(path);
  if (!bytes.ok()) return absl::NotFoundError(bytes.status().message());
  absl::StatusOr<std::string_view> body = CheckpointBody(*bytes, path);
  if (!body.ok()) return body.status();
  const auto bad = [&path] { return absl::DataLossError(absl::StrCat(path, " is corrupt")); };
  nn::ByteReader r(*body);
  std::uint32_t version = 0;
  std::string config;
  std::uint64_t episode = 0;
  if (!r.U32(&version) || version != kCheckpointVersion || !r.Bytes(&config, 1 << 24) ||
      !r.U64(&episode)) {
    return bad();
  }
  return static_cast<std::int64_t>(episode);
}

absl::Status DoubleDqnTrainer::SaveCheckpoint() const {
  nn::ByteWriter w;
  w.Raw(kCheckpointMagic, 4);
  w.U32(kCheckpointVersion);
  w.Bytes(ConfigWithoutEpisodes(config_).dump());
  w.U64(static_cast<std::uint64_t>(progress_.episode));
  w.U64(static_cast<std::uint64_t>(progress_.env_steps));
  w.U64(static_cast<std::uint64_t>(progress_.updates));
  w.F64(progress_.wall_seconds);
  w.F64(progress_.best_validation_steps);
  w.F64(progress_.loss);
  w.Floats(online_.params());
  w.Floats(target_.params());
  w.Floats(adam_.m());
  w.Floats(adam_.v());
  w.U64(static_cast<std::uint64_t>(adam_.steps()));
  w.Floats(best_params_);
  w.U64(nn::Checksum64(w.data()));
  return nn::WriteFileAtomic(CheckpointPath(options_.out_dir), w.data());
}

absl::Status DoubleDqnTrainer::LoadCheckpoint() {
  const std::string path = CheckpointPath(options_.out_dir);
  absl::StatusOr<std::string> bytes = nn::ReadFile(path);
  if (!bytes.ok())
    return absl::NotFoundError(absl::StrCat("nothing to resume: ", bytes.status().message()));
  auto bad = [&](const std::string& why) {
    return absl::DataLossError(absl::StrCat("checkpoint ", path, ": ", why));
  };
  absl::StatusOr<std::string_view> body = CheckpointBody(*bytes, path);
  if (!body.ok()) return body.status();
  nn::ByteReader r(*body);
  std::uint32_t version = 0;
  std::string config;
  std::uint64_t episode = 0, steps = 0, updates = 0, adam_steps = 0;
  const std::uint64_t n = static_cast<std::uint64_t>(online_.param_count());
  nn::FloatVector m, v;
  if (!r.U32(&version) || version != kCheckpointVersion) return bad("unsupported version");
  if (!r.Bytes(&config, 1 << 24) || !r.U64(&episode) || !r.U64(&steps) || !r.U64(&updates) ||
      !r.F64(&progress_.wall_seconds) || !r.F64(&progress_.best_validation_steps) ||
      !r.F64(&progress_.loss) || !r.Floats(&online_.params(), n) ||
      !r.Floats(&target_.params(), n) || !r.Floats(&m, n) || !r.Floats(&v, n) ||
      !r.U64(&adam_steps) || !r.Floats(&best_params_, n)) {
    return bad("truncated");
  }
  if (config != ConfigWithoutEpisodes(config_).dump()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the training config differs from the one ", path,
                     " was made with (only episodes and threads may change on --resume)"));
  }
  if (online_.params().size() != n || target_.params().size() != n || m.size() != n ||
      v.size() != n) {
    return bad("parameter count does not match the architecture");
  }
  adam_.m() = std::move(m);
  adam_.v() = std::move(v);
  adam_.set_steps(static_cast<std::int64_t>(adam_steps));
  progress_.episode = static_cast<std::int64_t>(episode);
  progress_.env_steps = static_cast<std::int64_t>(steps);
  progress_.updates = static_cast<std::int64_t>(updates);
  return absl::OkStatus();
}

absl::Status DoubleDqnTrainer::WriteCurveHeader(bool keep_rows) const {
  const std::string path = CurvePath(options_.out_dir);
  std::string kept;
  if (keep_rows) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // Header.
    while (std::getline(in, line)) {
      const long long episode = std::atoll(line.c_str());
      if (episode <= progress_.episode) kept += line + "\n";
    }
  }
  const std::string header =
      "episode,env_steps,updates,epsilon,loss,eval_mean_reward,eval_min_reward,eval_max_reward,"
      "val_mean_steps,val_failure_rate,val_mean_oracle_steps,wall_seconds\n";
  return nn::WriteFileAtomic(path, header + kept);
}

void DoubleDqnTrainer::AppendCurve(const EvalStats& e,
                                   const std::optional<ValidationStats>& v) const {
  std::ofstream out(CurvePath(options_.out_dir), std::ios::app);
  out << progress_.episode << ',' << progress_.env_steps << ',' << progress_.updates << ','
      << progress_.epsilon << ',' << progress_.loss << ',' << e.mean_reward << ',' << e.min_reward
      << ',' << e.max_reward << ',';
  if (v)
    out << v->mean_steps << ',' << v->failure_rate << ',' << v->mean_oracle_steps;
  else
    out << ",,";
  out << ',' << progress_.wall_seconds << '\n';
}

absl::Status DoubleDqnTrainer::WriteSummary() const {
  nlohmann::json j = {{"episodes", progress_.episode},
                      {"env_steps", progress_.env_steps},
                      {"updates", progress_.updates},
                      {"wall_seconds", progress_.wall_seconds},
                      {"best_validation_mean_steps", progress_.best_validation_steps}};
  if (progress_.validation) {
    j["last_validation"] = {{"searches", progress_.validation->searches},
                            {"mean_steps", progress_.validation->mean_steps},
                            {"failure_rate", progress_.validation->failure_rate},
                            {"mean_oracle_steps", progress_.validation->mean_oracle_steps}};
  }
  return nn::WriteFileAtomic(InDir(options_.out_dir, "summary.json"), j.dump(2) + "\n");
}

absl::Status DoubleDqnTrainer::Run() {
  if (absl::Status s = nn::WriteFileAtomic(InDir(options_.out_dir, "config.json"),
                                           config_.ToJson().dump(2) + "\n");
      !s.ok()) {
    return s;
  }
  if (absl::Status s = WriteCurveHeader(options_.resume); !s.ok()) return s;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point begin = Clock::now();
  const double wall_before = progress_.wall_seconds;
  const std::int64_t first_episode = progress_.episode;
  const std::int64_t first_steps = progress_.env_steps;
  Clock::time_point last_report = begin;
  auto report = [&](bool force) {
    const Clock::time_point now = Clock::now();
    const double run_secs = std::chrono::duration<double>(now - begin).count();
    progress_.wall_seconds = wall_before + run_secs;
    if (!force &&
        std::chrono::duration<double>(now - last_report).count() < options_.progress_seconds)
      return;
    last_report = now;
    progress_.replay_size = replay_.size();
    if (run_secs > 0) {
      progress_.episodes_per_second = (progress_.episode - first_episode) / run_secs;
      progress_.steps_per_second = (progress_.env_steps - first_steps) / run_secs;
    }
    progress_.eta_seconds =
        progress_.episodes_per_second > 0
            ? (config_.episodes - progress_.episode) / progress_.episodes_per_second
            : 0.0;
    if (options_.progress) options_.progress(progress_);
  };

  SearchEnv env(config_.EnvOptions());
  SearchState state(Area::Empty(2, 2));
  SourcePlane plane;  // Used by networks with the source plane.
  // Streams keyed by the episode this run starts at, so a resumed run is reproducible.
  Rng act_rng = MakeRng(config_.seed, 0xac70000 + first_episode);
  Rng sample_rng = MakeRng(config_.seed, 0x5a30000 + first_episode);

  while (progress_.episode < config_.episodes) {
    if (options_.should_stop && options_.should_stop()) {
      report(true);
      if (absl::Status s = SaveCheckpoint(); !s.ok()) return s;
      return absl::CancelledError(absl::StrCat("stopped at episode ", progress_.episode));
    }
    const Scenario sc = scenarios_->Generate(DeriveSeed(config_.seed, progress_.episode));
    if (absl::Status s = env.Reset(sc.area, sc.spec); !s.ok()) {
      return absl::InternalError(
          absl::StrCat("scenario of episode ", progress_.episode, ": ", s.message()));
    }
    state.Reset(sc.area);
    if (WithSourcePlane()) plane.Reset(sc.area, config_.background_cps);
    (void)state.Observe(env.first_measurement());
    const std::uint8_t* source = SourceValues(&plane, state);
    replay_.BeginEpisode(sc.area, env.first_measurement(), source);
    while (!env.done()) {
      progress_.epsilon = epsilon_(progress_.env_steps);
      const int action = Act(state, source, progress_.epsilon, act_rng);
      const StepResult r = env.Step(static_cast<Move>(action));
      (void)state.Observe(r.measurement);
      source = SourceValues(&plane, state);
      replay_.Add(action, static_cast<float>(r.reward), r.measurement, env.found(), source);
      ++progress_.env_steps;
      if (replay_.size() >= config_.learning_starts &&
          progress_.env_steps % config_.train_every_steps == 0) {
        if (const std::optional<float> loss = UpdateFromReplay(replay_, sample_rng)) {
          progress_.loss = progress_.updates <= 1 ? *loss : 0.99 * progress_.loss + 0.01 * *loss;
        }
      }
      if (progress_.env_steps % config_.target_update_steps == 0) SyncTarget();
    }
    ++progress_.episode;
    if (progress_.episode % config_.eval_every_episodes == 0) {
      progress_.eval = EvaluateEpsilon(DeriveSeed(config_.seed ^ 0xe7a1ULL, progress_.episode));
      std::optional<ValidationStats> v;
      if (progress_.episode % config_.validate_every_episodes == 0) {
        v = Validate();
        progress_.validation = v;
        if (v->mean_steps < progress_.best_validation_steps) {
          progress_.best_validation_steps = v->mean_steps;
          best_params_ = online_.params();
          nn::QNetwork best = online_;
          if (absl::Status s = nn::SaveModel(best, InDir(options_.out_dir, "best.rsqn")); !s.ok())
            return s;
        }
      }
      report(true);
      AppendCurve(*progress_.eval, v);
    }
    if (progress_.episode % config_.checkpoint_every_episodes == 0) {
      if (absl::Status s = SaveCheckpoint(); !s.ok()) return s;
      if (absl::Status s = nn::SaveModel(online_, InDir(options_.out_dir, "last.rsqn")); !s.ok())
        return s;
    }
    report(false);
  }
  // Final validation so that the last model competes for "best".
  const ValidationStats v = Validate();
  progress_.validation = v;
  if (v.mean_steps < progress_.best_validation_steps || best_params_.empty()) {
    progress_.best_validation_steps = v.mean_steps;
    best_params_ = online_.params();
    if (absl::Status s = nn::SaveModel(online_, InDir(options_.out_dir, "best.rsqn")); !s.ok())
      return s;
  }
  progress_.done = true;
  report(true);
  if (absl::Status s = SaveCheckpoint(); !s.ok()) return s;
  if (absl::Status s = nn::SaveModel(online_, InDir(options_.out_dir, "last.rsqn")); !s.ok())
    return s;
  return WriteSummary();
}

}  // namespace radsearch::rl
