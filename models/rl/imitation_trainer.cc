#include "models/rl/imitation_trainer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "models/eval/search_runner.h"
#include "models/nn/binary_io.h"
#include "models/nn/model_file.h"
#include "models/policy/bayes_policy.h"
#include "models/policy/detector_window.h"
#include "models/policy/dqn_policy.h"
#include "models/rl/config_json.h"
#include "models/sim/radiation_field.h"
#include "models/sim/shortest_paths.h"
#include "models/sim/site_layouts.h"

namespace radsearch::rl {

using nlohmann::json;

// ---------------------------------------------------------------- scenarios

absl::StatusOr<std::shared_ptr<const NavigatorScenarios>> NavigatorScenarios::Create(
    NavigatorScenarioOptions options) {
  if (options.sizes.empty() && options.layouts.empty()) {
    return absl::InvalidArgumentError("scenarios need sizes or layouts");
  }
  for (const int side : options.sizes) {
    if (side < Area::kMinSide || side > Area::kMaxSide) {
      return absl::InvalidArgumentError(
          absl::StrCat("scenario side ", side, " is off ", Area::kMinSide, "..", Area::kMaxSide));
    }
  }
  if (options.families.empty() && !options.sizes.empty()) {
    return absl::InvalidArgumentError("scenarios need at least one family");
  }
  for (const std::string& f : options.families) {
    if (f != "paper" && !ParseSiteFamily(f).ok()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "unknown scenario family '", f, "' (open, obstacles, floor, warehouse or paper)"));
    }
  }
  if (!(options.min_intensity_cps > 0.0 && options.max_intensity_cps >= options.min_intensity_cps &&
        options.max_intensity_cps <= kMaxSourceIntensityCps)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "scenario intensities need 0 < min <= max <= ", kMaxSourceIntensityCps, " cps"));
  }
  if (!(options.layout_share >= 0.0 && options.layout_share <= 1.0) ||
      (options.layout_share > 0.0 && options.layouts.empty()) ||
      (options.layout_share < 1.0 && options.sizes.empty())) {
    return absl::InvalidArgumentError(
        "layout_share must be in 0..1, above 0 only with layouts, and 1 without sizes");
  }
  return std::shared_ptr<const NavigatorScenarios>(new NavigatorScenarios(std::move(options)));
}

Scenario NavigatorScenarios::Generate(std::uint64_t seed) const {
  Rng rng = MakeRng(seed, 0x1a7);
  const NavigatorScenarioOptions& o = options_;
  Area area = Area::Empty(2, 2);
  if (!o.layouts.empty() && UniformReal(rng, 0.0, 1.0) < o.layout_share) {
    area = o.layouts[UniformInt(rng, 0, static_cast<int>(o.layouts.size()) - 1)];
  } else {
    const int side = o.sizes[UniformInt(rng, 0, static_cast<int>(o.sizes.size()) - 1)];
    const std::string& family =
        o.families[UniformInt(rng, 0, static_cast<int>(o.families.size()) - 1)];
    const std::uint64_t layout_seed = rng();
    if (family == "paper") {
      TrainingScenarioOptions t;
      t.width = t.height = side;
      area = TrainingScenarios(t).Generate(layout_seed).area;
    } else {
      SiteOptions s;
      s.family = *ParseSiteFamily(family);
      s.width = s.height = side;
      s.seed = layout_seed;
      absl::StatusOr<Area> a = GenerateSite(s);
      area = a.ok() ? *std::move(a) : Area::Empty(side, side);
    }
  }
  const std::vector<Cell> free = area.FreeCells();
  auto pick = [&] { return free[UniformInt(rng, 0, static_cast<int>(free.size()) - 1)]; };
  Scenario sc{area, {}, std::nullopt};
  sc.spec.start = pick();
  const ShortestPaths paths(area, sc.spec.start);
  Cell source = pick();
  for (int tries = 0; tries < 1000 && (source == sc.spec.start ||
                                       paths.Distance(source) == ShortestPaths::kUnreachable);
       ++tries) {
    source = pick();
  }
  if (source == sc.spec.start) {  // A single free node: put the start elsewhere if possible.
    for (Cell c : free) {
      if (c != source && paths.Distance(c) != ShortestPaths::kUnreachable) {
        source = c;
        break;
      }
    }
  }
  sc.spec.source = UniformPointInNode(source, rng);
  sc.spec.intensity_cps = std::exp(
      UniformReal(rng, std::log(o.min_intensity_cps), std::log(o.max_intensity_cps) + 1e-12));
  sc.spec.seed = rng();
  return sc;
}

nn::NetworkSpec DefaultWindowSpec() {
  nn::NetworkSpec s;
  s.view = nn::InputView::kDetectorWindow;
  s.input_channels = DetectorWindow::kPlanes;
  s.input_height = s.input_width = 16;
  s.window_cell = 4;
  s.convs = {{16, nn::Activation::kRelu, true}, {32, nn::Activation::kRelu, true}};
  s.dense = {{64, nn::Activation::kRelu}};
  s.num_actions = kNumMoves;
  s.move_features = 1;
  return s;
}

// ---------------------------------------------------------------- config

absl::StatusOr<ImitationConfig> ImitationConfig::FromJson(const json& j) {
  ImitationConfig c;
  try {
    if (!j.is_object()) return absl::InvalidArgumentError("imitation config: not an object");
    Reader r(j);
    r.Get("seed", &c.seed);
    r.Get("rounds", &c.rounds);
    r.Get("episodes_per_round", &c.episodes_per_round);
    r.Get("teacher_share_first", &c.teacher_share_first);
    r.Get("teacher_share_last", &c.teacher_share_last);
    r.Get("updates_per_round", &c.updates_per_round);
    r.Get("improve_rounds", &c.improve_rounds);
    r.Get("rollout_samples", &c.rollout_samples);
    r.Get("rollout_horizon", &c.rollout_horizon);
    r.Get("batch_size", &c.batch_size);
    r.Get("learning_rate", &c.learning_rate);
    r.Get("max_samples", &c.max_samples);
    r.Get("background_cps", &c.background_cps);
    r.Get("steps_per_side", &c.steps_per_side);
    r.Get("validation_searches", &c.validation_searches);
    r.Get("threads", &c.threads);
    r.Known("comment");
    r.Known("network");
    r.Known("scenarios");
    if (j.contains("network")) c.network = SpecFromJson(j.at("network"));
    if (j.contains("scenarios")) {
      const json& s = j.at("scenarios");
      Reader rs(s);
      NavigatorScenarioOptions& o = c.scenarios;
      rs.Get("sizes", &o.sizes);
      rs.Get("families", &o.families);
      rs.Get("min_intensity_cps", &o.min_intensity_cps);
      rs.Get("max_intensity_cps", &o.max_intensity_cps);
      rs.Get("layout_share", &o.layout_share);
      rs.Known("layouts");
      if (s.contains("layouts")) {
        for (const json& l : s.at("layouts")) {
          absl::StatusOr<Area> a = Area::FromLayoutText(l.get<std::string>());
          if (!a.ok()) {
            return absl::InvalidArgumentError(
                absl::StrCat("scenarios.layouts: ", a.status().message()));
          }
          o.layouts.push_back(*a);
        }
      }
      if (absl::Status st = rs.Unknown("scenarios."); !st.ok()) return st;
    }
    if (absl::Status st = r.Unknown(""); !st.ok()) return st;
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("imitation config: ", e.what()));
  } catch (const std::invalid_argument& e) {
    return absl::InvalidArgumentError(absl::StrCat("imitation config: ", e.what()));
  }
  if (absl::Status st = c.Validate(); !st.ok()) return st;
  return c;
}

absl::StatusOr<ImitationConfig> ImitationConfig::FromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read imitation config ", path));
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/true);
  if (j.is_discarded()) return absl::InvalidArgumentError(absl::StrCat(path, ": not valid JSON"));
  absl::StatusOr<ImitationConfig> c = FromJson(j);
  if (!c.ok()) return absl::InvalidArgumentError(absl::StrCat(path, ": ", c.status().message()));
  return c;
}

json ImitationConfig::ToJson() const {
  json layouts = json::array();
  for (const Area& a : scenarios.layouts) layouts.push_back(a.ToLayoutText());
  return {{"seed", seed},
          {"network", SpecToJson(network)},
          {"rounds", rounds},
          {"episodes_per_round", episodes_per_round},
          {"teacher_share_first", teacher_share_first},
          {"teacher_share_last", teacher_share_last},
          {"updates_per_round", updates_per_round},
          {"improve_rounds", improve_rounds},
          {"rollout_samples", rollout_samples},
          {"rollout_horizon", rollout_horizon},
          {"batch_size", batch_size},
          {"learning_rate", learning_rate},
          {"max_samples", max_samples},
          {"background_cps", background_cps},
          {"steps_per_side", steps_per_side},
          {"validation_searches", validation_searches},
          {"threads", threads},
          {"scenarios",
           {{"sizes", scenarios.sizes},
            {"families", scenarios.families},
            {"min_intensity_cps", scenarios.min_intensity_cps},
            {"max_intensity_cps", scenarios.max_intensity_cps},
            {"layout_share", scenarios.layout_share},
            {"layouts", layouts}}}};
}

absl::Status ImitationConfig::Validate() const {
  auto bad = [](const std::string& m) {
    return absl::InvalidArgumentError(absl::StrCat("imitation config: ", m));
  };
  if (network.view != nn::InputView::kDetectorWindow) {
    return bad("imitation trains detector-window networks (network.view: detector_window)");
  }
  if (absl::Status s = network.Validate(); !s.ok()) return bad(std::string(s.message()));
  if (network.num_actions != kNumMoves) return bad("the network must score the 4 moves");
  if (rounds < 1 || rounds > 100000) return bad("rounds must be 1..100000");
  if (improve_rounds < 0 || improve_rounds > 100000 || rollout_samples < 1 ||
      rollout_samples > 1000 || rollout_horizon < 0 || rollout_horizon > 10000) {
    return bad("improve_rounds 0..100000, rollout_samples 1..1000, rollout_horizon 0..10000");
  }
  if (episodes_per_round < 1 || updates_per_round < 0 || batch_size < 1 || batch_size > 4096) {
    return bad("episodes_per_round >= 1, updates_per_round >= 0, batch_size 1..4096");
  }
  if (!(teacher_share_first >= 0.0 && teacher_share_first <= 1.0 && teacher_share_last >= 0.0 &&
        teacher_share_last <= 1.0)) {
    return bad("teacher shares must be in 0..1");
  }
  if (!(learning_rate > 0.0f && learning_rate < 1.0f))
    return bad("learning_rate must be in (0, 1)");
  if (max_samples < batch_size) return bad("max_samples must hold at least a batch");
  if (absl::Status s = CheckBackground(background_cps, "background_cps"); !s.ok()) return s;
  if (steps_per_side < 1 || steps_per_side > 64) return bad("steps_per_side must be 1..64");
  if (validation_searches < 0 || threads < 1 || threads > 64) {
    return bad("validation_searches >= 0, threads 1..64");
  }
  absl::StatusOr<std::shared_ptr<const NavigatorScenarios>> s =
      NavigatorScenarios::Create(scenarios);
  if (!s.ok()) return bad(std::string(s.status().message()));
  return absl::OkStatus();
}

// ---------------------------------------------------------------- trainer

namespace {

constexpr char kCheckpointMagic[4] = {'R', 'S', 'I', 'T'};
constexpr std::uint32_t kCheckpointVersion = 1;
constexpr std::uint32_t kDataBlockMagic = 0x52534944;  // "RSID"

std::uint8_t AllowedMask(const Area& area, Cell at) {
  std::uint8_t mask = 0;
  for (int a = 0; a < kNumMoves; ++a) {
    if (area.IsFree(Neighbor(at, static_cast<Move>(a)))) mask |= static_cast<std::uint8_t>(1 << a);
  }
  return mask;
}

// Runs fn(i) for i < n on `threads` threads (each i once); results go wherever fn puts
// them, so the outcome does not depend on the schedule.
template <typename Fn>
void ParallelFor(int n, int threads, Fn fn) {
  std::atomic<int> next{0};
  auto work = [&] {
    for (int i; (i = next.fetch_add(1)) < n;) fn(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

absl::Status AppendFile(const std::string& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return absl::InternalError(absl::StrCat("cannot open ", path));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) {
      ::close(fd);
      return absl::InternalError(absl::StrCat("cannot write ", path));
    }
    done += static_cast<size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  return synced ? absl::OkStatus() : absl::InternalError(absl::StrCat("cannot sync ", path));
}

}  // namespace

absl::StatusOr<std::unique_ptr<ImitationTrainer>> ImitationTrainer::Create(Options options) {
  if (absl::Status s = options.config.Validate(); !s.ok()) return s;
  if (options.out_dir.empty()) return absl::InvalidArgumentError("no output folder");
  absl::StatusOr<nn::QNetwork> net = nn::QNetwork::Create(options.config.network);
  if (!net.ok()) return net.status();
  if (options.base) {
    if (!(options.base->spec() == options.config.network)) {
      return absl::InvalidArgumentError(
          absl::StrCat("the base model is ", options.base->spec().ToString(),
                       ", the config's network ", options.config.network.ToString()));
    }
    net->params() = options.base->params();
  } else {
    net->Init(options.config.seed);
  }
  if (!options.scenarios) {
    absl::StatusOr<std::shared_ptr<const NavigatorScenarios>> s =
        NavigatorScenarios::Create(options.config.scenarios);
    if (!s.ok()) return s.status();
    options.scenarios = *s;
  }
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot create ", options.out_dir));
  std::unique_ptr<ImitationTrainer> t(new ImitationTrainer(std::move(options), *std::move(net)));
  if (t->options_.resume) {
    if (absl::Status s = t->Load(); !s.ok()) return s;
  } else {
    std::filesystem::remove(t->options_.out_dir + "/data.bin", ec);
    std::filesystem::remove(t->options_.out_dir + "/checkpoint.bin", ec);
  }
  return t;
}

ImitationTrainer::ImitationTrainer(Options options, nn::QNetwork net)
    : options_(std::move(options)),
      config_(options_.config),
      scenarios_(options_.scenarios),
      net_(std::move(net)),
      adam_(net_.param_count(), {config_.learning_rate, 0.9f, 0.999f, 1e-8f}) {
  progress_.rounds = config_.rounds + config_.improve_rounds;
  progress_.best_validation_steps = std::numeric_limits<double>::infinity();
}

float ImitationTrainer::CrossEntropy(const float* q, const unsigned char* allowed, int teacher,
                                     float* dq) {
  float top = -std::numeric_limits<float>::infinity();
  for (int a = 0; a < kNumMoves; ++a) {
    if (allowed[a]) top = std::max(top, q[a]);
  }
  double z = 0.0;
  for (int a = 0; a < kNumMoves; ++a) {
    if (allowed[a]) z += std::exp(static_cast<double>(q[a] - top));
  }
  for (int a = 0; a < kNumMoves; ++a) {
    dq[a] = allowed[a] ? static_cast<float>(std::exp(static_cast<double>(q[a] - top)) / z) : 0.0f;
  }
  dq[teacher] -= 1.0f;
  return static_cast<float>(std::log(z) - (q[teacher] - top));
}

void ImitationTrainer::PlayEpisode(const std::shared_ptr<const nn::QNetwork>& snapshot,
                                   std::uint64_t index, double beta, std::vector<Sample>* out,
                                   int* agreed) const {
  const std::uint64_t stream = static_cast<std::uint64_t>(progress_.round) * 1000003 + index;
  const Scenario sc = scenarios_->Generate(DeriveSeed(config_.seed, stream));
  const int side = std::max(sc.area.width(), sc.area.height());
  SearchEnvOptions eo;
  eo.background_cps = config_.background_cps;
  eo.max_steps = config_.steps_per_side * side;
  SearchEnv env(eo);
  if (!env.Reset(sc.area, sc.spec).ok()) return;
  SearchSetup setup{sc.spec.start, std::nullopt, sc.spec.seed, config_.background_cps};
  BayesPolicy teacher{BayesPolicy::Options{}};
  DqnPolicy student(snapshot, DqnPolicy::kDefaultRevisitPenalty);
  if ((!Improving() && !teacher.Reset(sc.area, setup).ok()) ||
      !student.Reset(sc.area, setup).ok()) {
    return;
  }
  SearchState state(sc.area);
  (void)state.Observe(env.first_measurement());
  Rng rng = MakeRng(DeriveSeed(config_.seed, stream), 0xbe7a);
  const int size = net_.input_size();
  const bool improving = Improving();
  while (!env.done()) {
    const std::optional<Move> t = improving ? std::optional<Move>(RolloutLabel(student, state, rng))
                                            : teacher.NextMove(state);
    if (!t) break;
    const float* input = student.NetworkInput(state);
    Sample s;
    s.teacher = static_cast<std::uint8_t>(*t);
    s.allowed = AllowedMask(sc.area, state.position());
    s.planes.resize(static_cast<size_t>(size));
    for (int k = 0; k < size; ++k) {
      s.planes[static_cast<size_t>(k)] =
          static_cast<std::uint8_t>(std::lround(std::clamp(input[k], 0.0f, 1.0f) * 255.0f));
    }
    s.features = student.MoveFeatures(state);
    out->push_back(std::move(s));
    const Move mine = *student.NextMove(state);
    if (mine == *t) ++*agreed;
    const Move move = UniformReal(rng, 0.0, 1.0) < beta ? *t : mine;
    (void)state.Observe(env.Step(move).measurement);
  }
}

Move ImitationTrainer::RolloutLabel(DqnPolicy& student, const SearchState& state, Rng& rng) const {
  const Area& area = state.area();
  const Cell here = state.position();
  const SourcePosterior& posterior = *student.SharedPosterior(state);
  const std::vector<double>& mass = posterior.NodeMass();
  const std::vector<double>& intensity = posterior.NodeIntensityMean();
  std::discrete_distribution<int> node_of(mass.begin(), mass.end());
  struct Draw {
    Cell node;
    std::optional<RadiationField> field;
    std::optional<ShortestPaths> paths;
    std::uint64_t seed = 0;
  };
  std::vector<Draw> draws(static_cast<size_t>(config_.rollout_samples));
  for (Draw& d : draws) {
    const int j = node_of(rng);
    d.node = area.CellAt(j);
    const double i = std::max(1.0, intensity[static_cast<size_t>(j)]);
    d.field.emplace(area, UniformPointInNode(d.node, rng), i, config_.background_cps);
    d.paths.emplace(area, d.node);
    d.seed = rng();
  }
  const Move own = *student.NextMove(state);
  double best_cost = std::numeric_limits<double>::infinity();
  Move best = own;
  // The network's own move first, so that it keeps ties.
  std::vector<Move> moves = {own};
  for (Move m : kAllMoves) {
    if (m != own && area.IsFree(Neighbor(here, m))) moves.push_back(m);
  }
  for (const Move first : moves) {
    double cost = 0.0;
    for (const Draw& d : draws) {
      DqnPolicy policy = student;
      SearchState s = state;
      Rng counts = MakeRng(d.seed, 0xc0);
      Cell at = Neighbor(here, first);
      if (!area.IsFree(at)) at = here;
      int moves_made = 1;
      auto measure = [&](Cell c) {
        const double mean = d.field->Rate(c);
        return Measurement{c, static_cast<double>(std::poisson_distribution<long>(mean)(counts)),
                           1.0};
      };
      (void)s.Observe(measure(at));
      for (int h = 0; h < config_.rollout_horizon && at != d.node; ++h) {
        const std::optional<Move> next = policy.NextMove(s);
        if (!next) break;
        const Cell to = Neighbor(at, *next);
        if (area.IsFree(to)) at = to;
        ++moves_made;
        (void)s.Observe(measure(at));
      }
      const int left = d.paths->Distance(at);
      cost += moves_made + (at == d.node || left == ShortestPaths::kUnreachable ? 0 : left);
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = first;
    }
  }
  return best;
}

double ImitationTrainer::Update(int updates) {
  if (data_.empty() || updates <= 0) return 0.0;
  Rng rng = MakeRng(config_.seed, 0xb000 + static_cast<std::uint64_t>(progress_.round));
  const int batch = config_.batch_size;
  const int size = net_.input_size();
  nn::FloatVector input(static_cast<size_t>(batch) * size);
  nn::FloatVector dq(static_cast<size_t>(batch) * kNumMoves);
  nn::FloatVector grads(static_cast<size_t>(net_.param_count()));
  nn::QNetwork::Workspace ws;
  double total = 0.0;
  const float scale = 1.0f / 255.0f;
  for (int u = 0; u < updates; ++u) {
    std::vector<const Sample*> picked(static_cast<size_t>(batch));
    for (int i = 0; i < batch; ++i) {
      const Sample& s =
          data_[static_cast<size_t>(UniformInt(rng, 0, static_cast<int>(data_.size()) - 1))];
      picked[static_cast<size_t>(i)] = &s;
      float* dst = input.data() + static_cast<size_t>(i) * size;
      for (int k = 0; k < size; ++k) dst[k] = s.planes[static_cast<size_t>(k)] * scale;
    }
    const float* q = net_.Forward(input.data(), batch, &ws);
    const bool features = net_.spec().move_features > 0;
    const float w = net_.MoveFeatureWeight();
    double loss = 0.0;
    double dw = 0.0;
    for (int i = 0; i < batch; ++i) {
      const Sample& s = *picked[static_cast<size_t>(i)];
      unsigned char allowed[kNumMoves];
      for (int a = 0; a < kNumMoves; ++a) allowed[a] = (s.allowed >> a) & 1;
      if (!allowed[s.teacher]) allowed[s.teacher] = 1;
      float scores[kNumMoves];
      for (int a = 0; a < kNumMoves; ++a) {
        scores[a] = q[static_cast<size_t>(i) * kNumMoves + a] +
                    (features ? w * s.features[static_cast<size_t>(a)] : 0.0f);
      }
      float* d = dq.data() + static_cast<size_t>(i) * kNumMoves;
      loss += CrossEntropy(scores, allowed, s.teacher, d);
      for (int a = 0; a < kNumMoves; ++a) {
        d[a] /= static_cast<float>(batch);
        dw += d[a] * s.features[static_cast<size_t>(a)];
      }
    }
    std::fill(grads.begin(), grads.end(), 0.0f);
    net_.Backward(dq.data(), &ws, grads.data());
    if (features) grads.back() = static_cast<float>(dw);
    adam_.Step(net_.params().data(), grads.data());
    total += loss / batch;
    ++progress_.updates;
  }
  return total / updates;
}

ImitationTrainer::Validation ImitationTrainer::Validate(bool teacher) const {
  Validation v;
  const int n = config_.validation_searches;
  if (n == 0) return v;
  const auto snapshot = std::make_shared<nn::QNetwork>(net_);
  std::vector<int> steps(static_cast<size_t>(n), 0);
  std::vector<char> found(static_cast<size_t>(n), 0);
  ParallelFor(n, config_.threads, [&](int i) {
    const Scenario sc =
        scenarios_->Generate(DeriveSeed(config_.seed ^ 0x5a11da7e, static_cast<std::uint64_t>(i)));
    SearchOptions so;
    so.env.background_cps = config_.background_cps;
    so.env.max_steps = config_.steps_per_side * std::max(sc.area.width(), sc.area.height());
    so.estimate = false;
    std::unique_ptr<Policy> p;
    if (teacher) {
      p = std::make_unique<BayesPolicy>(BayesPolicy::Options{});
    } else {
      p = std::make_unique<DqnPolicy>(snapshot, DqnPolicy::kDefaultRevisitPenalty);
    }
    absl::StatusOr<SearchRecord> r = RunSearch(sc.area, sc.spec, *p, sc.spec.seed, so);
    if (!r.ok()) return;
    steps[static_cast<size_t>(i)] = r->search_time();
    found[static_cast<size_t>(i)] = r->found;
  });
  for (int i = 0; i < n; ++i) {
    v.steps += steps[static_cast<size_t>(i)];
    v.failures += found[static_cast<size_t>(i)] ? 0.0 : 1.0;
  }
  v.steps /= n;
  v.failures /= n;
  return v;
}

absl::Status ImitationTrainer::SaveRound(const std::vector<Sample>& added, int played_round) {
  const std::string& dir = options_.out_dir;
  nn::ByteWriter block;
  block.U32(kDataBlockMagic);
  block.U32(static_cast<std::uint32_t>(played_round));
  block.U64(added.size());
  for (const Sample& s : added) {
    block.Raw(&s.teacher, 1);
    block.Raw(&s.allowed, 1);
    block.Raw(s.planes.data(), s.planes.size());
    block.Raw(s.features.data(), sizeof(s.features));
  }
  block.U64(nn::Checksum64(block.data()));
  if (absl::Status s = AppendFile(dir + "/data.bin", block.data()); !s.ok()) return s;

  nn::ByteWriter w;
  w.Raw(kCheckpointMagic, 4);
  w.U32(kCheckpointVersion);
  w.U32(static_cast<std::uint32_t>(progress_.round));
  w.U64(static_cast<std::uint64_t>(progress_.episodes));
  w.U64(static_cast<std::uint64_t>(progress_.updates));
  w.F64(progress_.wall_seconds);
  w.F64(progress_.best_validation_steps);
  w.U32(teacher_validation_ ? 1 : 0);
  w.F64(teacher_validation_ ? teacher_validation_->steps : 0.0);
  w.F64(teacher_validation_ ? teacher_validation_->failures : 0.0);
  w.Floats(net_.params());
  w.Floats(adam_.m());
  w.Floats(adam_.v());
  w.U64(static_cast<std::uint64_t>(adam_.steps()));
  w.U64(nn::Checksum64(w.data()));
  if (absl::Status s = nn::WriteFileAtomic(dir + "/checkpoint.bin", w.data()); !s.ok()) return s;
  return nn::SaveModel(net_, dir + "/last.rsqn");
}

void ImitationTrainer::Keep(Sample s) {
  if (static_cast<std::int64_t>(data_.size()) < config_.max_samples) {
    data_.push_back(std::move(s));
  } else {
    data_[static_cast<size_t>(next_slot_)] = std::move(s);
    next_slot_ = (next_slot_ + 1) % config_.max_samples;
  }
}

absl::StatusOr<std::int64_t> ImitationCheckpointEpisodes(const std::string& out_dir) {
  absl::StatusOr<std::string> bytes = nn::ReadFile(out_dir + "/checkpoint.bin");
  if (!bytes.ok()) return absl::NotFoundError(absl::StrCat("no checkpoint in ", out_dir));
  std::uint64_t checksum = 0;
  if (bytes->size() < 32 || bytes->compare(0, 4, std::string(kCheckpointMagic, 4)) != 0) {
    return absl::DataLossError(absl::StrCat(out_dir, "/checkpoint.bin is not an imitation one"));
  }
  std::memcpy(&checksum, bytes->data() + bytes->size() - 8, 8);
  if (checksum != nn::Checksum64(std::string_view(*bytes).substr(0, bytes->size() - 8))) {
    return absl::DataLossError(absl::StrCat(out_dir, "/checkpoint.bin is corrupt"));
  }
  nn::ByteReader r(std::string_view(*bytes).substr(4));
  std::uint32_t version = 0, round = 0;
  std::uint64_t episodes = 0;
  if (!r.U32(&version) || version != kCheckpointVersion || !r.U32(&round) || !r.U64(&episodes)) {
    return absl::DataLossError(absl::StrCat(out_dir, "/checkpoint.bin is corrupt"));
  }
  return static_cast<std::int64_t>(episodes);
}

absl::Status ImitationTrainer::Load() {
  const std::string& dir = options_.out_dir;
  absl::StatusOr<std::string> bytes = nn::ReadFile(dir + "/checkpoint.bin");
  if (!bytes.ok()) return absl::NotFoundError(absl::StrCat("no checkpoint in ", dir));
  auto corrupt = [&](const std::string& what) {
    return absl::DataLossError(absl::StrCat(dir, "/", what, " is corrupt"));
  };
  if (bytes->size() < 12 || bytes->compare(0, 4, std::string(kCheckpointMagic, 4)) != 0) {
    return corrupt("checkpoint.bin");
  }
  std::uint64_t checksum = 0;
  std::memcpy(&checksum, bytes->data() + bytes->size() - 8, 8);
  if (checksum != nn::Checksum64(std::string_view(*bytes).substr(0, bytes->size() - 8))) {
    return corrupt("checkpoint.bin");
  }
  nn::ByteReader r(std::string_view(*bytes).substr(4, bytes->size() - 12));
  std::uint32_t version = 0, round = 0, has_teacher = 0;
  std::uint64_t episodes = 0, updates = 0, steps = 0;
  double teacher_steps = 0.0, teacher_failures = 0.0;
  const auto n = static_cast<std::uint64_t>(net_.param_count());
  if (!r.U32(&version) || version != kCheckpointVersion || !r.U32(&round) || !r.U64(&episodes) ||
      !r.U64(&updates) || !r.F64(&progress_.wall_seconds) ||
      !r.F64(&progress_.best_validation_steps) || !r.U32(&has_teacher) || !r.F64(&teacher_steps) ||
      !r.F64(&teacher_failures) || !r.Floats(&net_.params(), n) || !r.Floats(&adam_.m(), n) ||
      !r.Floats(&adam_.v(), n) || !r.U64(&steps) || net_.params().size() != n ||
      adam_.m().size() != n || adam_.v().size() != n) {
    return corrupt("checkpoint.bin");
  }
  adam_.set_steps(static_cast<std::int64_t>(steps));
  progress_.round = static_cast<int>(round);
  progress_.episodes = static_cast<std::int64_t>(episodes);
  progress_.updates = static_cast<std::int64_t>(updates);
  if (has_teacher) teacher_validation_ = Validation{teacher_steps, teacher_failures};

  // The data of every saved round, as it was when the round was saved.
  absl::StatusOr<std::string> data = nn::ReadFile(dir + "/data.bin");
  if (!data.ok()) return corrupt("data.bin");
  const size_t size = static_cast<size_t>(net_.input_size());
  size_t at = 0;
  std::string kept;
  while (at + 16 <= data->size()) {
    nn::ByteReader b(std::string_view(*data).substr(at));
    std::uint32_t magic = 0, block_round = 0;
    std::uint64_t count = 0;
    b.U32(&magic);
    b.U32(&block_round);
    b.U64(&count);
    const size_t record = size + 2 + sizeof(Sample::features);
    if (count > (data->size() - at) / record) break;
    const size_t length = 16 + count * record;
    if (magic != kDataBlockMagic || at + length + 8 > data->size()) break;
    std::uint64_t sum = 0;
    std::memcpy(&sum, data->data() + at + length, 8);
    if (sum != nn::Checksum64(std::string_view(*data).substr(at, length))) break;
    if (block_round >= round) break;  // Saved after the checkpoint: the round is replayed.
    std::vector<Sample> added(count);
    const char* p = data->data() + at + 16;
    for (Sample& s : added) {
      s.teacher = static_cast<std::uint8_t>(p[0]);
      s.allowed = static_cast<std::uint8_t>(p[1]);
      s.planes.assign(p + 2, p + 2 + size);
      std::memcpy(s.features.data(), p + 2 + size, sizeof(s.features));
      p += record;
    }
    for (Sample& s : added) Keep(std::move(s));
    kept.append(*data, at, length + 8);
    at += length + 8;
  }
  // Drop what a round left half-written, so that the next block follows the last whole one.
  if (kept.size() != data->size()) {
    if (absl::Status s = nn::WriteFileAtomic(dir + "/data.bin", kept); !s.ok()) return s;
  }
  progress_.samples = static_cast<std::int64_t>(data_.size());
  return absl::OkStatus();
}

absl::Status ImitationTrainer::Run() {
  const std::string& dir = options_.out_dir;
  if (absl::Status s = nn::WriteFileAtomic(dir + "/config.json", config_.ToJson().dump(2) + "\n");
      !s.ok()) {
    return s;
  }
  if (!options_.resume || !std::filesystem::exists(dir + "/curve.csv")) {
    std::ofstream(dir + "/curve.csv")
        << "round,samples,episodes,updates,teacher_share,loss,accuracy,validation_steps,"
           "validation_failures,teacher_steps,wall_seconds\n";
  }
  if (!teacher_validation_) teacher_validation_ = Validate(/*teacher=*/true);
  progress_.teacher_steps = teacher_validation_->steps;
  const auto started = std::chrono::steady_clock::now();
  const double seconds_before = progress_.wall_seconds;
  const int first_round = progress_.round;
  const int total = config_.rounds + config_.improve_rounds;
  while (progress_.round < total) {
    const double f =
        config_.rounds > 1
            ? std::min(1.0, static_cast<double>(progress_.round) / (config_.rounds - 1))
            : 1.0;
    const double beta = config_.teacher_share_first +
                        (config_.teacher_share_last - config_.teacher_share_first) * f;
    std::vector<std::vector<Sample>> played(static_cast<size_t>(config_.episodes_per_round));
    std::vector<int> agreed(played.size(), 0);
    std::atomic<bool> stopped{false};
    const auto snapshot = std::make_shared<const nn::QNetwork>(net_);
    ParallelFor(config_.episodes_per_round, config_.threads, [&](int i) {
      if (stopped || (options_.should_stop && options_.should_stop())) {
        stopped = true;
        return;
      }
      PlayEpisode(snapshot, static_cast<std::uint64_t>(i), beta, &played[static_cast<size_t>(i)],
                  &agreed[static_cast<size_t>(i)]);
    });
    if (stopped) return absl::CancelledError("stopped; the last whole round is saved");
    std::vector<Sample> added;
    int agree = 0;
    for (size_t i = 0; i < played.size(); ++i) {
      agree += agreed[i];
      for (Sample& s : played[i]) added.push_back(std::move(s));
    }
    progress_.accuracy = added.empty() ? 0.0 : static_cast<double>(agree) / added.size();
    progress_.episodes += config_.episodes_per_round;
    for (const Sample& s : added) Keep(s);
    progress_.samples = static_cast<std::int64_t>(data_.size());
    progress_.loss = Update(config_.updates_per_round);
    const Validation v = Validate(/*teacher=*/false);
    progress_.validation_steps = v.steps;
    progress_.validation_failures = v.failures;
    ++progress_.round;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    progress_.wall_seconds = seconds_before + elapsed;
    progress_.eta_seconds = elapsed / (progress_.round - first_round) * (total - progress_.round);
    if (v.steps < progress_.best_validation_steps || config_.validation_searches == 0) {
      progress_.best_validation_steps = v.steps;
      if (absl::Status s = nn::SaveModel(net_, dir + "/best.rsqn"); !s.ok()) return s;
    }
    if (absl::Status s = SaveRound(added, progress_.round - 1); !s.ok()) return s;
    std::ofstream(dir + "/curve.csv", std::ios::app) << absl::StrFormat(
        "%d,%d,%d,%d,%.3f,%.4f,%.4f,%.3f,%.4f,%.3f,%.0f\n", progress_.round, progress_.samples,
        progress_.episodes, progress_.updates, beta, progress_.loss, progress_.accuracy, v.steps,
        v.failures, teacher_validation_->steps, progress_.wall_seconds);
    progress_.done = progress_.round >= total;
    if (options_.progress) options_.progress(progress_);
  }
  return absl::OkStatus();
}

}  // namespace radsearch::rl
