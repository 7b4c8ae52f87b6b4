// radsearch-train: trains the search Q-network from scratch (or from a base model) with
// double DQN, and benchmarks the learner.
#include <sys/utsname.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/command_line.h"
#include "models/estimate/source_plane.h"
#include "models/eval/evaluator.h"
#include "models/eval/machine.h"
#include "models/experiments/svg_plot.h"
#include "models/nn/binary_io.h"
#include "models/nn/model_file.h"
#include "models/policy/policy_registry.h"
#include "models/rl/double_dqn_trainer.h"
#include "models/rl/imitation_trainer.h"
#include "models/store/model_store.h"

namespace radsearch {
namespace {

std::string FormatDuration(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  const int t = static_cast<int>(s);
  return absl::StrFormat("%d:%02d:%02d", t / 3600, (t / 60) % 60, t % 60);
}

// One status line; redrawn in place on a terminal, a plain line every 10 s otherwise.
class ProgressPrinter {
 public:
  ProgressPrinter() : tty_(isatty(2) != 0) {}
  void operator()(const rl::TrainProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (!tty_ && !p.done && now - last_ < std::chrono::seconds(10)) return;
    last_ = now;
    std::string eval = "-";
    if (p.eval) eval = absl::StrFormat("%.1f/%.1f", p.eval->mean_reward, p.eval->min_reward);
    std::string val = "-";
    if (p.validation) {
      val = absl::StrFormat("%.2f (%.1f%% fail, oracle %.2f)", p.validation->mean_steps,
                            100 * p.validation->failure_rate, p.validation->mean_oracle_steps);
    }
    const std::string line = absl::StrFormat(
        "ep %d/%d  %.0f ep/s  %.0f steps/s  eps %.3f  loss %.4f  eval reward %s  val steps %s  "
        "elapsed %s  ETA %s",
        p.episode, p.total_episodes, p.episodes_per_second, p.steps_per_second, p.epsilon, p.loss,
        eval, val, FormatDuration(p.wall_seconds), FormatDuration(p.eta_seconds));
    if (tty_) {
      std::fprintf(stderr, "\r\033[K%s", line.c_str());
      if (p.done) std::fprintf(stderr, "\n");
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point last_{};
};

// Whether the training config file sets "network" (false without a file).
bool ConfigNamesNetwork(const std::string& config_path) {
  if (config_path.empty()) return false;
  std::ifstream in(config_path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("network");
}

int Benchmark(double seconds, int threads) {
  using Clock = std::chrono::steady_clock;
  auto elapsed = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  std::printf("radsearch-train benchmark on %s\n", MachineDescription().c_str());
  rl::TrainConfig config;
  config.threads = threads;
  config.learning_starts = 2000;
  config.replay_capacity = 100000;
  const std::string dir = "/tmp/radsearch-train-benchmark-" + std::to_string(getpid());

  // Environment steps per second, one core, random moves over training scenarios.
  {
    const TrainingScenarios gen;
    SearchEnv env;
    SearchState state(Area::Empty(2, 2));
    Rng rng(1);
    std::int64_t steps = 0;
    std::uint64_t episode = 0;
    const auto t0 = Clock::now();
    while (elapsed(t0) < seconds) {
      const Scenario sc = gen.Generate(episode++);
      (void)env.Reset(sc.area, sc.spec);
      state.Reset(sc.area);
      (void)state.Observe(env.first_measurement());
      while (!env.done()) {
        (void)state.Observe(env.Step(static_cast<Move>(rng() % 4)).measurement);
        ++steps;
      }
    }
    std::printf("environment steps/s (one core, with SearchState updates): %.0f\n",
                steps / elapsed(t0));
  }
  // Single-state inference latency with the authors' network.
  {
    nn::QNetwork net = *nn::QNetwork::Create(config.network);
    net.Init(1);
    nn::QNetwork::Workspace ws;
    SearchState state(Area::Empty(10, 10));
    (void)state.Observe({{0, 0}, 30, 1});
    nn::FloatVector input(net.input_size());
    std::int64_t n = 0;
    float sink = 0;
    const auto t0 = Clock::now();
    while (elapsed(t0) < seconds) {
      for (int i = 0; i < 1000; ++i, ++n) {
        state.WriteNetworkInput(input.data(), 12, 12);
        sink += net.Forward(input.data(), 1, &ws)[0];
      }
    }
    std::printf("single-state inference (input planes + forward): %.2f us%s\n",
                1e6 * elapsed(t0) / n, sink == 12345.f ? " " : "");
  }
  // What a model with the source plane adds per move: the plane's posterior takes in the
  // new measurement and is turned into the plane (random walks on the paper's test areas).
  {
    const TrainingScenarios gen;
    SearchEnv env;
    SearchState state(Area::Empty(2, 2));
    SourcePlane plane;
    Rng rng(3);
    std::int64_t n = 0;
    std::uint64_t episode = 0;
    unsigned sink = 0;
    double busy = 0.0;
    while (busy < seconds) {
      const Scenario sc = gen.Generate(episode++);
      (void)env.Reset(sc.area, sc.spec);
      state.Reset(sc.area);
      (void)state.Observe(env.first_measurement());
      const auto t0 = Clock::now();
      plane.Reset(sc.area, SearchEnvOptions{}.background_cps);
      for (; !env.done(); ++n) {
        plane.CatchUp(state);
        sink += plane.Values()[0];
        (void)state.Observe(env.Step(static_cast<Move>(rng() % 4)).measurement);
      }
      busy += elapsed(t0);
    }
    std::printf("source-plane update per move (models with the source plane): %.1f us%s\n",
                1e6 * busy / n, sink == 12345u ? " " : "");
  }
  // Double-DQN updates per second: batch 32, the authors' network, replay sampling included
  // (the records drawn on one thread, their states rebuilt on the learner threads).
  for (int t : {1, threads}) {
    rl::TrainConfig c = config;
    c.threads = t;
    c.episodes = 1;
    rl::DoubleDqnTrainer::Options o;
    o.config = c;
    o.out_dir = dir;
    auto trainer = rl::DoubleDqnTrainer::Create(o);
    if (!trainer.ok()) {
      std::fprintf(stderr, "%s\n", std::string(trainer.status().message()).c_str());
      return 1;
    }
    rl::ReplayBuffer replay(100000);
    const TrainingScenarios gen;
    SearchEnv env;
    Rng rng(2);
    std::uint64_t episode = 0;
    while (replay.size() < 5000) {
      const Scenario sc = gen.Generate(episode++);
      (void)env.Reset(sc.area, sc.spec);
      replay.BeginEpisode(sc.area, env.first_measurement());
      while (!env.done()) {
        const int a = static_cast<int>(rng() % 4);
        const StepResult r = env.Step(static_cast<Move>(a));
        replay.Add(a, static_cast<float>(r.reward), r.measurement, env.found());
      }
    }
    std::int64_t n = 0;
    const auto t0 = Clock::now();
    while (elapsed(t0) < seconds) {
      for (int i = 0; i < 100; ++i) n += (*trainer)->UpdateFromReplay(replay, rng) ? 1 : 0;
    }
    std::printf(
        "double-DQN updates/s (batch 32 sampled from the replay and rebuilt, as in training; %d "
        "learner thread%s): %.0f\n",
        t, t == 1 ? "" : "s", n / elapsed(t0));
  }
  std::printf(
      "replay memory for 2,500,000 transitions: %.0f MiB (%.0f MiB with 10 x 10 source "
      "planes)\n",
      rl::ReplayBuffer(2500000).MemoryBytes() / 1048576.0,
      rl::ReplayBuffer(2500000, 100).MemoryBytes() / 1048576.0);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return 0;
}

// Paired evaluation of a model against the baselines on the paper's test areas: the
// figures that go into a published model's metadata.
nlohmann::json EvaluateForMetadata(const std::shared_ptr<const nn::QNetwork>& net, int searches) {
  nlohmann::json rows = nlohmann::json::array();
  const std::pair<const char*, Area> areas[] = {{"empty", Area::Empty(10, 10)},
                                                {"one-wall", OneWallArea()}};
  for (const auto& [layout, area] : areas) {
    for (double intensity : {500.0, 1000.0}) {
      const TestScenarios scenarios(area, {0, 0}, intensity);
      nlohmann::json row = {
          {"layout", layout}, {"intensity", intensity}, {"searches", searches}, {"seed", 1}};
      for (const char* policy : {"dqn", "gradient", "oracle"}) {
        EvaluationOptions o;
        o.policy = policy;
        o.policy_options.network = net;
        o.episodes = searches;
        o.seed = 1;
        absl::StatusOr<EvaluationSummary> s = Evaluate(scenarios, o);
        if (!s.ok()) continue;
        row[policy] = {{"mean_steps", s->mean_steps}, {"failure_rate", s->failure_rate}};
        row["mean_oracle_steps"] = s->mean_oracle_steps;
      }
      if (row.contains("dqn") && row["mean_oracle_steps"].get<double>() > 0) {
        row["dqn_over_oracle"] =
            row["dqn"]["mean_steps"].get<double>() / row["mean_oracle_steps"].get<double>();
        row["dqn_over_gradient"] =
            row["dqn"]["mean_steps"].get<double>() / row["gradient"]["mean_steps"].get<double>();
      }
      rows.push_back(row);
    }
  }
  return rows;
}

// Publishes a training run's best model into a model store with its metadata.
int Publish(const std::string& run, const std::string& store_dir, const std::string& name,
            int searches) {
  auto fail = [](const std::string& m) {
    std::fprintf(stderr, "radsearch-train: %s\n", m.c_str());
    return 1;
  };
  absl::StatusOr<nn::QNetwork> net = nn::LoadModel(run + "/best.rsqn");
  if (!net.ok()) return fail(std::string(net.status().message()));
  absl::StatusOr<std::string> config = nn::ReadFile(run + "/config.json");
  absl::StatusOr<std::string> summary = nn::ReadFile(run + "/summary.json");
  if (!config.ok() || !summary.ok())
    return fail("the run folder lacks config.json or summary.json (unfinished?)");
  // The command that trained the run; a run without its command.txt is reproduced by its
  // config.json (which holds every setting, the seed and the episode count included).
  absl::StatusOr<std::string> command = nn::ReadFile(run + "/command.txt");
  std::string command_line = command.ok()
                                 ? std::string(absl::StripTrailingAsciiWhitespace(*command))
                                 : "radsearch-train --config " + run + "/config.json --out RUN";
  auto shared = std::make_shared<const nn::QNetwork>(*net);
  nlohmann::json metadata = {{"base", nullptr},
                             {"layout_hashes", nlohmann::json::array()},
                             {"training",
                              {{"config", nlohmann::json::parse(*config)},
                               {"result", nlohmann::json::parse(*summary)},
                               {"machine", MachineDescription()},
                               {"command", command_line}}},
                             {"evaluation", EvaluateForMetadata(shared, searches)}};
  const ModelStore store(store_dir);
  absl::StatusOr<ModelVersion> v = store.Publish(name, *net, metadata);
  if (!v.ok()) return fail(std::string(v.status().message()));
  std::printf("published %s version %d in %s\n%s\n", name.c_str(), v->version, v->dir.c_str(),
              v->metadata["evaluation"].dump(2).c_str());
  return 0;
}

// Writes the command line that started a run into it, for a model published from it.
absl::Status WriteCommand(const std::string& out, int argc, char** argv) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  std::string line = "radsearch-train";
  for (int i = 1; i < argc; ++i) absl::StrAppend(&line, " ", argv[i]);
  return nn::WriteFileAtomic(out + "/command.txt", line + "\n");
}

// The learning curves of an imitation run from its curve.csv: curve.svg (the validation search
// time of the network and of bayes per round) and curve-agreement.svg (the share of the round's
// states where the network chose the teacher's move, before the round's updates).
absl::Status PlotImitationCurves(const std::string& run) {
  std::ifstream in(run + "/curve.csv");
  if (!in) return absl::NotFoundError(absl::StrCat("no curve.csv in ", run));
  std::string line;
  std::getline(in, line);  // The header.
  experiments::Series net("network"), teacher("bayes (the teacher)"), agree("agreement");
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::atof(cell.c_str()));
    if (v.size() < 11) continue;
    net.x.push_back(v[0]);
    net.y.push_back(v[7]);
    teacher.x.push_back(v[0]);
    teacher.y.push_back(v[9]);
    agree.x.push_back(v[0]);
    agree.y.push_back(100 * v[6]);
  }
  experiments::LinePlot time("Validation searches: mean search time (failures at the limit)",
                             "round", "moves");
  time.series = {net, teacher};
  experiments::LinePlot agreement("States where the network picks the teacher's move", "round", "%",
                                  false, 0.0, 100.0);
  agreement.series = {agree};
  if (absl::Status s = nn::WriteFileAtomic(run + "/curve.svg", experiments::RenderLinePlot(time));
      !s.ok()) {
    return s;
  }
  return nn::WriteFileAtomic(run + "/curve-agreement.svg", experiments::RenderLinePlot(agreement));
}

// --imitation: a detector-window navigator learns from bayes (rl::ImitationTrainer).
int TrainImitation(const std::string& config_path, const std::string& out, bool resume,
                   const std::string& base, std::optional<std::uint64_t> seed, int threads,
                   int argc, char** argv) {
  auto fail = [](const absl::Status& s) {
    std::fprintf(stderr, "radsearch-train: %s\n", std::string(s.message()).c_str());
    return 1;
  };
  rl::ImitationConfig config;
  if (!config_path.empty()) {
    absl::StatusOr<rl::ImitationConfig> c = rl::ImitationConfig::FromFile(config_path);
    if (!c.ok()) return fail(c.status());
    config = *c;
  }
  if (seed) config.seed = *seed;
  if (threads > 0) config.threads = threads;
  rl::ImitationTrainer::Options options;
  options.config = config;
  options.out_dir = out;
  options.resume = resume;
  if (!base.empty()) {
    absl::StatusOr<nn::QNetwork> net = nn::LoadModel(base);
    if (!net.ok()) return fail(net.status());
    if (!ConfigNamesNetwork(config_path)) options.config.network = net->spec();
    options.base = *net;
  }
  options.progress = [](const rl::ImitationProgress& p) {
    std::fprintf(stderr,
                 "round %d/%d  %lld states  loss %.4f  agrees %.1f%%  val steps %.2f (%.1f%% "
                 "fail; bayes %.2f)  elapsed %s  ETA %s\n",
                 p.round, p.rounds, static_cast<long long>(p.samples), p.loss, 100 * p.accuracy,
                 p.validation_steps, 100 * p.validation_failures, p.teacher_steps,
                 FormatDuration(p.wall_seconds).c_str(), FormatDuration(p.eta_seconds).c_str());
  };
  absl::StatusOr<std::unique_ptr<rl::ImitationTrainer>> trainer =
      rl::ImitationTrainer::Create(options);
  if (!trainer.ok()) return fail(trainer.status());
  std::fprintf(stderr,
               "radsearch-train: imitation of bayes, %s -> %s (seed %llu, %d rounds, network %s) "
               "on %s\n",
               config_path.empty() ? "defaults" : config_path.c_str(), out.c_str(),
               static_cast<unsigned long long>(options.config.seed), options.config.rounds,
               options.config.network.ToString().c_str(), MachineDescription().c_str());
  if (!resume) {
    if (absl::Status w = WriteCommand(out, argc, argv); !w.ok()) return fail(w);
  }
  if (absl::Status s = (*trainer)->Run(); !s.ok()) return fail(s);
  const rl::ImitationProgress& p = (*trainer)->progress();
  const nlohmann::json summary = {{"method", "imitation of bayes (DAgger)"},
                                  {"rounds", p.round},
                                  {"episodes", p.episodes},
                                  {"updates", p.updates},
                                  {"states", p.samples},
                                  {"best_validation_steps", p.best_validation_steps},
                                  {"bayes_validation_steps", p.teacher_steps},
                                  {"wall_seconds", p.wall_seconds}};
  if (absl::Status w = nn::WriteFileAtomic(out + "/summary.json", summary.dump(2) + "\n");
      !w.ok()) {
    return fail(w);
  }
  if (absl::Status w = PlotImitationCurves(out); !w.ok()) return fail(w);
  return 0;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "radsearch-train: train the search Q-network with double DQN (paper appendix B).\n"
      "Writes command.txt, config.json, curve.csv, checkpoint.bin, best.rsqn, last.rsqn and\n"
      "summary.json into --out; --resume continues a stopped run from its checkpoint."};
  AddVersionFlag(app, "radsearch-train");
  std::string config_path;
  std::string out;
  std::string base;
  std::int64_t episodes = 0;
  std::uint64_t seed = 0;
  bool resume = false;
  bool benchmark = false;
  double bench_seconds = 3.0;
  int threads = 0;
  app.add_option("--config", config_path,
                 "Training config (JSON); every key optional, unknown keys are errors");
  app.add_option("--out", out, "Output folder");
  app.add_option("--episodes", episodes, "Override the config's episode count")->check(Positive());
  AddSeedOption(app, &seed, "Override the config's seed");
  app.add_option("--threads", threads, "Override the learner threads")->check(CLI::Range(1, 64));
  app.add_option("--base", base,
                 "Start from this model file (fine-tuning) instead of random weights; a config "
                 "without a \"network\" key takes the base's architecture");
  app.add_flag("--resume", resume, "Continue from --out/checkpoint.bin (the replay is refilled)");
  std::string plot;
  app.add_option("--plot", plot,
                 "Draw an imitation run's learning curves (curve.svg, curve-agreement.svg) from "
                 "its curve.csv and exit");
  bool imitation = false;
  app.add_flag("--imitation", imitation,
               "Train a detector-window navigator (any area up to 64 x 64) by imitation of "
               "bayes: --config is then an imitation config (models/rl/configs/navigator.json)");
  app.add_flag("--benchmark", benchmark, "Print learner and inference speed and exit");
  app.add_option("--benchmark-seconds", bench_seconds, "Seconds per benchmark figure")
      ->check(Positive());
  std::string publish;
  std::string store = "models/pretrained";
  std::string model_name = kDefaultModelName;
  app.add_option("--publish", publish,
                 "Publish this run folder's best.rsqn into --store as the next version of --model, "
                 "with its config, training figures and a paired evaluation as metadata");
  app.add_option("--store", store, "Model store for --publish")->capture_default_str();
  app.add_option("--model", model_name, "Model name for --publish")->capture_default_str();
  int publish_searches = 200;
  app.add_option("--publish-searches", publish_searches,
                 "Searches per area and intensity in --publish's paired evaluation")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  if (std::optional<int> done = ParseCommandLine(app, argc, argv, "radsearch-train")) return *done;
  if (benchmark) return Benchmark(bench_seconds, threads > 0 ? threads : 2);
  if (!publish.empty()) return Publish(publish, store, model_name, publish_searches);
  if (!plot.empty()) {
    if (absl::Status s = PlotImitationCurves(plot); !s.ok()) {
      std::fprintf(stderr, "radsearch-train: %s\n", std::string(s.message()).c_str());
      return 1;
    }
    return 0;
  }
  if (out.empty()) {
    std::fprintf(stderr, "radsearch-train: --out is required (see --help)\n");
    return 2;
  }
  if (imitation) {
    return TrainImitation(config_path, out, resume, base,
                          app.count("--seed") ? std::optional<std::uint64_t>(seed) : std::nullopt,
                          threads, argc, argv);
  }
  rl::TrainConfig config;
  if (!config_path.empty()) {
    absl::StatusOr<rl::TrainConfig> c = rl::TrainConfig::FromFile(config_path);
    if (!c.ok()) {
      std::fprintf(stderr, "radsearch-train: %s\n", std::string(c.status().message()).c_str());
      return 1;
    }
    config = *c;
  }
  if (episodes > 0) config.episodes = episodes;
  if (app.count("--seed")) config.seed = seed;
  if (threads > 0) config.threads = threads;
  rl::DoubleDqnTrainer::Options options;
  options.config = config;
  options.out_dir = out;
  options.resume = resume;
  if (!base.empty()) {
    absl::StatusOr<nn::QNetwork> net = nn::LoadModel(base);
    if (!net.ok()) {
      std::fprintf(stderr, "radsearch-train: %s\n", std::string(net.status().message()).c_str());
      return 1;
    }
    // A recipe without a "network" of its own (a fine-tuning recipe) trains the base's.
    if (!ConfigNamesNetwork(config_path)) options.config.network = net->spec();
    options.base = *net;
  }
  ProgressPrinter printer;
  options.progress = [&printer](const rl::TrainProgress& p) { printer(p); };
  absl::StatusOr<std::unique_ptr<rl::DoubleDqnTrainer>> trainer =
      rl::DoubleDqnTrainer::Create(options);
  if (!trainer.ok()) {
    std::fprintf(stderr, "radsearch-train: %s\n", std::string(trainer.status().message()).c_str());
    return 1;
  }
  std::fprintf(stderr, "radsearch-train: %s -> %s (seed %llu, %lld episodes, network %s) on %s\n",
               config_path.empty() ? "paper defaults" : config_path.c_str(), out.c_str(),
               static_cast<unsigned long long>(config.seed),
               static_cast<long long>(config.episodes), options.config.network.ToString().c_str(),
               MachineDescription().c_str());
  if (!resume) {
    if (absl::Status w = WriteCommand(out, argc, argv); !w.ok()) {
      std::fprintf(stderr, "radsearch-train: %s\n", std::string(w.message()).c_str());
      return 1;
    }
  }
  const absl::Status s = (*trainer)->Run();
  if (!s.ok()) {
    std::fprintf(stderr, "radsearch-train: %s\n", std::string(s.message()).c_str());
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace radsearch

int main(int argc, char** argv) {
  return radsearch::RunToolMain("radsearch-train", radsearch::Main, argc, argv);
}
