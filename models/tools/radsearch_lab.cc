// radsearch-lab: offline simulation and evaluation of search policies.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/command_line.h"
#include "models/eval/evaluator.h"
#include "models/eval/search_json.h"
#include "models/eval/search_runner.h"
#include "models/eval/text_map.h"
#include "models/experiments/reproduce.h"
#include "models/nn/binary_io.h"
#include "models/policy/bayes_policy.h"
#include "models/policy/gradient_policy.h"
#include "models/policy/policy_registry.h"
#include "models/sim/scenarios.h"
#include "models/sim/site_layouts.h"

namespace radsearch {
namespace {

// Flags shared by the commands that run searches.
struct CommonFlags {
  std::string layout;
  std::string start = "0,0";
  double intensity = 1000.0;
  std::string policy = "gradient";
  PolicySettings settings;              // The navigator's own, as given (PolicyInfo::settings).
  std::vector<double> intensity_range;  // bayes: MIN, MAX cps; empty = its default.
  std::string model;  // dqn: a model file or store version folder; empty = the shipped default.
  std::uint64_t seed = 1;
  int max_steps = 100;
  double background = 25.0;
  double told_background = 0.0;  // What the navigator and the estimate are told; 0 = background.
  double background_uncertainty = 0.0;  // bayes, dqn: how well it knows the told background.
  double dwell = 1.0;
  bool json = false;
};

// The flags of the navigators' own settings, one per setting name that some policy takes
// (PolicyInfo::settings), its help prefixed with the policies that take it.
void AddPolicyFlags(CLI::App* cmd, CommonFlags* f) {
  std::map<std::string, std::vector<std::string>> takers;
  std::vector<PolicySetting> settings;
  for (const PolicyInfo& p : PolicyRegistry::Global().List()) {
    for (const PolicySetting& s : p.settings) {
      if (takers[s.name].empty()) settings.push_back(s);
      takers[s.name].push_back(p.name);
    }
  }
  for (const PolicySetting& s : settings) {
    const std::string flag = "--" + s.name;
    const std::string help = absl::StrCat(absl::StrJoin(takers[s.name], ", "), ": ", s.help);
    const std::string name = s.name;
    switch (s.kind) {
      case PolicySetting::Kind::kFlag:
        cmd->add_flag_function(
            flag, [f, name](std::int64_t) { f->settings[name] = 1.0; }, help);
        break;
      case PolicySetting::Kind::kInteger:
        cmd->add_option_function<int>(
               flag, [f, name](const int& v) { f->settings[name] = v; }, help)
            ->check(CLI::Range(static_cast<int>(s.min), static_cast<int>(s.max)));
        break;
      case PolicySetting::Kind::kNumber:
        cmd->add_option_function<double>(
               flag, [f, name](const double& v) { f->settings[name] = v; }, help)
            ->check(CLI::Range(s.min, s.max));
        break;
    }
  }
  const BayesPolicy::Options bayes;
  cmd->add_option("--intensity-range", f->intensity_range,
                  absl::StrCat("bayes: MIN,MAX cps, the range of the posterior's intensity "
                               "levels and of the source estimate, when the source's strength "
                               "is known that well (default ",
                               bayes.posterior.min_intensity_cps, ",",
                               bayes.posterior.max_intensity_cps, ")"))
      ->delimiter(',')
      ->expected(2)
      ->check(Positive());
  cmd->add_option("--model", f->model,
                  "dqn model: a .rsqn file or a store version folder (default: the shipped model)");
}

void AddCommonFlags(CLI::App* cmd, CommonFlags* f, bool with_policy) {
  cmd->add_option("--layout", f->layout, LayoutHelp("The area"))->required();
  cmd->add_option("--start", f->start, "Detector start node X,Y")->capture_default_str();
  cmd->add_option("--intensity", f->intensity, "Source intensity I in cps (lambda = b + I/d^2)")
      ->check(NonNegative())
      ->capture_default_str();
  if (with_policy) {
    cmd->add_option(
           "--policy", f->policy,
           "Navigator: " + absl::StrJoin(
                               [] {
                                 std::vector<std::string> n;
                                 for (const PolicyInfo& p : PolicyRegistry::Global().List())
                                   n.push_back(p.name);
                                 return n;
                               }(),
                               ", "))
        ->capture_default_str();
    AddPolicyFlags(cmd, f);
  }
  AddSeedOption(*cmd, &f->seed, "Random seed")->capture_default_str();
  cmd->add_option("--max-steps", f->max_steps, "Step limit T")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--background", f->background, "Background rate b in cps")
      ->check(Positive())
      ->capture_default_str();
  cmd->add_option("--told-background", f->told_background,
                  "Background rate in cps that the navigator and the estimate are told, where it "
                  "is not the true one (--background): how a search fares when the team's "
                  "background figure is off (default: the true one)")
      ->check(Positive());
  cmd->add_option("--background-uncertainty", f->background_uncertainty,
                  "bayes, and dqn with a source-plane model: how well the background is known, "
                  "the standard deviation of log b about the told one (0.3: to within about "
                  "30 %); the navigator learns b from the counts (default 0: known exactly)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--dwell", f->dwell, "Seconds per measurement")
      ->check(CLI::Range(1e-3, 3600.0))
      ->capture_default_str();
  cmd->add_flag("--json", f->json, "Print one JSON object instead of text");
}

PolicyOptions ToPolicyOptions(const CommonFlags& f) {
  PolicyOptions o;
  o.settings = f.settings;
  o.model_path = f.model;
  if (f.intensity_range.size() == 2) {
    o.min_intensity_cps = f.intensity_range[0];
    o.max_intensity_cps = f.intensity_range[1];
  }
  return o;
}

// The physics and the estimate after each search: a told intensity range bounds the
// estimate as it does the policy's posterior.
SearchOptions ToSearchOptions(const CommonFlags& f) {
  SearchOptions o;
  o.env.background_cps = f.background;
  o.told_background_cps = f.told_background;
  o.background_uncertainty = f.background_uncertainty;
  o.env.dwell_seconds = f.dwell;
  o.env.max_steps = f.max_steps;
  if (f.intensity_range.size() == 2) {
    o.min_intensity_cps = f.intensity_range[0];
    o.max_intensity_cps = f.intensity_range[1];
  }
  return o;
}

// A one-line error and exit code 1.
int Fail(const absl::Status& status) {
  std::fprintf(stderr, "radsearch-lab: %s\n", std::string(status.message()).c_str());
  return 1;
}

// Redraws one progress line on a terminal; prints nothing when stderr is not one.
class Progress {
 public:
  explicit Progress(std::string label) : label_(std::move(label)), tty_(isatty(2) != 0) {}
  void operator()(int done, int total) {
    if (!tty_) return;
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count();
    const double rate = secs > 0 ? done / secs : 0.0;
    const double eta = rate > 0 ? (total - done) / rate : 0.0;
    std::fprintf(stderr, "\r%s %d/%d episodes  %.0f/s  ETA %.0fs   ", label_.c_str(), done, total,
                 rate, eta);
    if (done == total) std::fprintf(stderr, "\r%*s\r", 70, "");
    std::fflush(stderr);
  }

 private:
  std::string label_;
  bool tty_;
  std::chrono::steady_clock::time_point begin_ = std::chrono::steady_clock::now();
};

int RunSimulate(const CommonFlags& f, const std::string& source_text) {
  absl::StatusOr<AreaAndStart> loaded = LoadAreaAndStart(f.layout, f.start, ShippedLayoutDir());
  if (!loaded.ok()) return Fail(loaded.status());
  absl::StatusOr<Point> source = ParsePoint(source_text);
  if (!source.ok())
    return Fail(absl::InvalidArgumentError(absl::StrCat("--source: ", source.status().message())));
  absl::StatusOr<std::unique_ptr<Policy>> policy =
      PolicyRegistry::Global().Create(f.policy, ToPolicyOptions(f));
  if (!policy.ok()) return Fail(policy.status());
  if (absl::Status s =
          PolicyRegistry::Global().CheckBackgroundUncertainty(f.policy, f.background_uncertainty);
      !s.ok()) {
    return Fail(s);
  }
  EpisodeSpec spec{loaded->start, *source, f.intensity, DeriveSeed(f.seed, 1)};
  const SearchOptions options = ToSearchOptions(f);
  absl::StatusOr<SearchRecord> record =
      RunSearch(loaded->area, spec, **policy, DeriveSeed(f.seed, 2), options);
  if (!record.ok()) return Fail(record.status());
  if (f.json) {
    std::cout << SearchRecordToJson(*record).dump() << "\n";
    return 0;
  }
  std::cout << DrawSearchMap(loaded->area, {record->path, *source, record->estimate});
  std::cout << absl::StrFormat(
      "policy %s: %s (shortest path %d), reward %.1f\n", record->policy,
      record->found
          ? absl::StrFormat("stood on the source's node after %d moves", record->found_steps)
          : std::string("never stood on the source's node"),
      record->oracle_steps, record->total_reward);
  std::cout << absl::StrFormat("search ended after %d moves (%s), %.2f m from the source\n",
                               record->steps, SearchEndName(record->end), record->final_distance);
  std::cout << absl::StrFormat("source   (%.2f, %.2f)  %.0f cps\n", source->x, source->y,
                               f.intensity);
  const auto& est = record->estimate;
  if (est && est->has_signal) {
    std::cout << absl::StrFormat(
        "estimate (%.2f, %.2f)  %.0f cps   +- (%.2f, %.2f) m, %.0f cps   [log-likelihood ratio "
        "%.1f]\n",
        est->position.x, est->position.y, est->intensity_cps, est->sigma_x, est->sigma_y,
        est->sigma_intensity, est->log_likelihood_ratio);
  } else {
    std::cout << "estimate none: the measurements hold no source signal\n";
  }
  return 0;
}

// What `evaluate` runs beyond the common flags.
struct EvalFlags {
  int episodes = 200;
  int threads = 2;
  std::string source;           // Empty: sources drawn uniformly over the free area.
  bool estimate = false;        // Estimate the source after every search.
  bool by_source_node = false;  // Add the mean extra moves per source node.
};

absl::StatusOr<EvaluationSummary> EvaluateFlags(const CommonFlags& f, const AreaAndStart& loaded,
                                                const EvalFlags& e, std::optional<double> q) {
  std::optional<TestScenarios> scenarios;
  if (e.source.empty()) {
    scenarios.emplace(loaded.area, loaded.start, f.intensity);
  } else {
    absl::StatusOr<Point> source = ParsePoint(e.source);
    if (!source.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--source: ", source.status().message()));
    }
    scenarios.emplace(loaded.area, loaded.start, f.intensity, *source);
  }
  if (absl::Status s =
          PolicyRegistry::Global().CheckBackgroundUncertainty(f.policy, f.background_uncertainty);
      !s.ok()) {
    return s;
  }
  EvaluationOptions options;
  options.policy = f.policy;
  options.policy_options = ToPolicyOptions(f);
  if (q) options.policy_options.settings["q"] = *q;
  options.episodes = e.episodes;
  options.seed = f.seed;
  options.threads = e.threads;
  options.search = ToSearchOptions(f);
  options.search.estimate = e.estimate;
  options.progress = Progress(absl::StrCat(f.policy, q ? absl::StrFormat(" q=%.2f", *q) : ""));
  return Evaluate(*scenarios, options);
}

int RunEvaluate(const CommonFlags& f, const EvalFlags& e) {
  absl::StatusOr<AreaAndStart> loaded = LoadAreaAndStart(f.layout, f.start, ShippedLayoutDir());
  if (!loaded.ok()) return Fail(loaded.status());
  absl::StatusOr<EvaluationSummary> s = EvaluateFlags(f, *loaded, e, std::nullopt);
  if (!s.ok()) return Fail(s.status());
  std::optional<NodeExtraMoves> extra;
  if (e.by_source_node) extra = ExtraMovesBySourceNode(loaded->area, s->outcomes);
  if (f.json) {
    nlohmann::json j = EvaluationToJson(*s);
    j["policy"] = f.policy;
    j["intensity"] = f.intensity;
    j["seed"] = f.seed;
    j["layout"] = f.layout;
    if (extra) j["by_source_node"] = ExtraMovesToJson(loaded->area, *extra);
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << absl::StrFormat(
      "%s on %s, %.0f cps, %d searches from (%s), seed %d\n"
      "  found %d (failure rate %.1f %%): the detector stood on the source's node\n"
      "  mean search time %.2f moves to the source's node (failures at the limit of %d), %.2f "
      "over found\n"
      "  mean shortest path %.2f moves  (ratio %.2fx)\n"
      "  stopped %d (%.1f %% not stopped): the stopping rule ended the search, after %.2f moves "
      "on average,\n"
      "    %.2f m from the source, %d of them off the source's node; all searches %.2f moves\n",
      f.policy, f.layout, f.intensity, s->episodes, f.start, f.seed, s->found,
      100.0 * s->failure_rate, s->mean_steps, f.max_steps, s->mean_steps_found,
      s->mean_oracle_steps, s->mean_oracle_steps > 0 ? s->mean_steps / s->mean_oracle_steps : 0.0,
      s->stopped, 100.0 * s->stop_failure_rate, s->mean_stop_steps, s->mean_stop_distance,
      s->wrong_stops, s->mean_search_steps);
  if (s->estimates > 0) {
    std::cout << absl::StrFormat(
        "  estimate: a signal in %d of %d searches; mean error x %.3f m, y %.3f m, intensity %.1f "
        "%%\n",
        s->estimates_with_signal, s->estimates, s->mean_error_x, s->mean_error_y,
        100.0 * s->mean_error_intensity);
  }
  if (extra) std::cout << "\n" << DrawExtraMovesMap(loaded->area, *extra);
  return 0;
}

int RunTuneGradient(CommonFlags f, const EvalFlags& e, const std::vector<double>& qs) {
  f.policy = "gradient";
  absl::StatusOr<AreaAndStart> loaded = LoadAreaAndStart(f.layout, f.start, ShippedLayoutDir());
  if (!loaded.ok()) return Fail(loaded.status());
  nlohmann::json rows = nlohmann::json::array();
  double best_q = 0.0;
  double best_steps = 1e300;
  if (!f.json) {
    std::cout << absl::StrFormat("gradient search on %s, %.0f cps, %d searches per q, seed %d\n",
                                 f.layout, f.intensity, e.episodes, f.seed);
    std::cout << "     q   mean moves   failure %   found within 20 / 40 / 60 moves\n";
  }
  for (double q : qs) {
    absl::StatusOr<EvaluationSummary> s = EvaluateFlags(f, *loaded, e, q);
    if (!s.ok()) return Fail(s.status());
    int within[3] = {0, 0, 0};
    for (const EpisodeOutcome& o : s->outcomes) {
      for (int k = 0; k < 3; ++k) within[k] += (o.found && o.steps <= 20 * (k + 1)) ? 1 : 0;
    }
    const double n = s->episodes;
    if (f.json) {
      nlohmann::json row = EvaluationToJson(*s);
      row["q"] = q;
      row["found_within"] = {{"20", within[0] / n}, {"40", within[1] / n}, {"60", within[2] / n}};
      rows.push_back(row);
    } else {
      std::cout << absl::StrFormat("%6.2f   %10.2f   %9.1f   %5.2f / %5.2f / %5.2f\n", q,
                                   s->mean_steps, 100.0 * s->failure_rate, within[0] / n,
                                   within[1] / n, within[2] / n);
    }
    if (s->mean_steps < best_steps) {
      best_steps = s->mean_steps;
      best_q = q;
    }
  }
  if (f.json) {
    std::cout << nlohmann::json{{"layout", f.layout},     {"intensity", f.intensity},
                                {"episodes", e.episodes}, {"seed", f.seed},
                                {"results", rows},        {"best_q", best_q}}
                     .dump()
              << "\n";
  } else {
    std::cout << absl::StrFormat("best q = %.2f (lowest mean search time, %.2f moves)\n", best_q,
                                 best_steps);
  }
  return 0;
}

struct LayoutFlags {
  std::string family;
  int width = 20;
  int height = 20;
  std::uint64_t seed = 1;
  std::string out;  // Empty: standard output.
};

int RunLayouts(const LayoutFlags& f) {
  absl::StatusOr<SiteFamily> family = ParseSiteFamily(f.family);
  absl::StatusOr<Area> area =
      family.ok() ? GenerateSite({*family, f.width, f.height, f.seed}) : family.status();
  if (!area.ok()) {
    std::fprintf(stderr, "radsearch-lab layouts: %s\n",
                 std::string(area.status().message()).c_str());
    return 2;
  }
  const std::string text = area->ToLayoutText();
  if (f.out.empty()) {
    std::fputs(text.c_str(), stdout);
    return 0;
  }
  if (absl::Status s = nn::WriteFileAtomic(f.out, text); !s.ok()) {
    std::fprintf(stderr, "radsearch-lab layouts: %s\n", std::string(s.message()).c_str());
    return 1;
  }
  std::fprintf(stderr, "wrote %s: %s, %d x %d, %d walls, seed %llu\n", f.out.c_str(),
               f.family.c_str(), f.width, f.height, area->num_walls(),
               static_cast<unsigned long long>(f.seed));
  return 0;
}

int RunPolicies(bool json) {
  nlohmann::json list = nlohmann::json::array();
  for (const PolicyInfo& p : PolicyRegistry::Global().List()) {
    if (json) {
      list.push_back({{"name", p.name},
                      {"description", p.description},
                      {"evaluation_only", p.evaluation_only}});
    } else {
      std::cout << absl::StrFormat("%-10s %s\n", p.name, p.description);
    }
  }
  if (json) std::cout << list.dump() << "\n";
  return 0;
}

int RunReproduce(experiments::ReproduceOptions o, int argc, char** argv) {
  std::vector<std::string> args(argv, argv + argc);
  args[0] = "radsearch-lab";
  o.command = absl::StrJoin(args, " ");
  const auto t0 = std::chrono::steady_clock::now();
  o.progress = [t0](const std::string& line) {
    std::fprintf(stderr, "[%5.0f s] %s\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                 line.c_str());
  };
  if (absl::Status s = experiments::Reproduce(o); !s.ok()) {
    std::fprintf(stderr, "radsearch-lab reproduce: %s\n", std::string(s.message()).c_str());
    return 1;
  }
  std::printf("wrote %s/REPORT.md\n", o.out_dir.c_str());
  return 0;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "radsearch-lab: simulate radiation source searches offline and evaluate search policies.\n"
      "Physics: Poisson counts with mean dwell * (b + I/d^2), b alone when a wall blocks the\n"
      "line of sight; 1 m moves on the area's grid; a search ends on the source's node."};
  app.require_subcommand(1);
  AddVersionFlag(app, "radsearch-lab");

  CommonFlags sim_flags;
  std::string source;
  CLI::App* sim = app.add_subcommand("simulate", "Run one search and show its path and estimate");
  AddCommonFlags(sim, &sim_flags, true);
  sim->add_option("--source", source, "True source position X,Y in metres (may be negative)")
      ->required();

  CommonFlags eval_flags;
  EvalFlags eval_extra;
  CLI::App* eval = app.add_subcommand(
      "evaluate", "Run many searches with sources drawn uniformly over the free area (paper 2.3)");
  AddCommonFlags(eval, &eval_flags, true);
  eval->add_option("--episodes", eval_extra.episodes, "Number of searches")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  eval->add_option("--threads", eval_extra.threads, "Worker threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  eval->add_option("--source", eval_extra.source,
                   "Fix the source at X,Y metres (only the noise differs between searches)");
  eval->add_flag("--estimate", eval_extra.estimate,
                 "Estimate the source after every search and report the mean errors");
  eval->add_flag("--by-source-node", eval_extra.by_source_node,
                 "Also show where the time goes: a map of the mean extra moves (beyond the "
                 "shortest path) of the searches whose source lies at each node");

  CommonFlags tune_flags;
  EvalFlags tune_extra;
  std::vector<double> qs = {0.03, 0.07, 0.16, 0.35, 0.80, 1.78};
  CLI::App* tune = app.add_subcommand(
      "tune-gradient", "Tune the gradient search's q by the paper's protocol (appendix C.1)");
  AddCommonFlags(tune, &tune_flags, false);
  tune->add_option("--episodes", tune_extra.episodes, "Searches per q")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  tune->add_option("--threads", tune_extra.threads, "Worker threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  tune->add_option("--q-values", qs, "Temperatures to try")->delimiter(',')->capture_default_str();

  bool policies_json = false;
  CLI::App* pol = app.add_subcommand("policies", "List the navigators");
  pol->add_flag("--json", policies_json, "Print JSON");

  LayoutFlags layout;
  int side = 0;
  CLI::App* lay = app.add_subcommand(
      "layouts",
      "Write a seeded layout of a site family as text (the layout-file format): open (no "
      "wall), obstacles (4-7 rectangles of 2-5 m), floor (7 m deep rooms with 1 m doors off "
      "2 m corridors, some rooms behind rooms), warehouse (racks with 2 m aisles and cross "
      "aisles); node (0, 0) is free and reaches every free node");
  lay->add_option("--family", layout.family, "open, obstacles, floor or warehouse")->required();
  lay->add_option("--size", side, "nodes a side of a square area (sets --width and --height)")
      ->check(CLI::Range(Area::kMinSide, Area::kMaxSide));
  lay->add_option("--width", layout.width, "nodes along x")
      ->check(CLI::Range(Area::kMinSide, Area::kMaxSide))
      ->capture_default_str();
  lay->add_option("--height", layout.height, "nodes along y")
      ->check(CLI::Range(Area::kMinSide, Area::kMaxSide))
      ->capture_default_str();
  AddSeedOption(*lay, &layout.seed, "Seeds the layout")->capture_default_str();
  lay->add_option("--out", layout.out, "Layout file to write (default: standard output)");

  experiments::ReproduceOptions repro;
  repro.layout_dir = ShippedLayoutDir();
  CLI::App* rep = app.add_subcommand(
      "reproduce",
      "Run the paper's experiments for every navigator (search: Figures 8-9, gs-tuning: A1, "
      "trap1: 10, trap2: 11 with a 6,000-episode fine-tune, estimate: Table 1) and write CSV "
      "tables, SVG plots and REPORT.md into --out");
  rep->add_option("--out", repro.out_dir, "Output folder")->required();
  rep->add_option("--only", repro.only,
                  "One experiment: search, gs-tuning, trap1, trap2 or estimate");
  AddSeedOption(*rep, &repro.seed, "Seeds every search and the bootstrap")->capture_default_str();
  rep->add_flag("--quick", repro.quick, "Reduced runs and a short fine-tune (about a minute)");
  rep->add_option("--threads", repro.threads, "Worker threads")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  rep->add_option("--navigators", repro.navigators, "Navigators (registry names)")
      ->delimiter(',')
      ->capture_default_str();

  if (std::optional<int> done = ParseCommandLine(app, argc, argv, "radsearch-lab")) return *done;
  if (rep->parsed()) return RunReproduce(repro, argc, argv);
  if (sim->parsed()) return RunSimulate(sim_flags, source);
  if (eval->parsed()) return RunEvaluate(eval_flags, eval_extra);
  if (tune->parsed()) return RunTuneGradient(tune_flags, tune_extra, qs);
  if (pol->parsed()) return RunPolicies(policies_json);
  if (lay->parsed()) {
    if (side > 0) layout.width = layout.height = side;
    return RunLayouts(layout);
  }
  return 2;
}

}  // namespace
}  // namespace radsearch

int main(int argc, char** argv) {
  return radsearch::RunToolMain("radsearch-lab", radsearch::Main, argc, argv);
}
