#include "models/experiments/reproduce.h"

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/status_macros.h"
#include "models/eval/evaluator.h"
#include "models/eval/machine.h"
#include "models/eval/search_runner.h"
#include "models/experiments/metrics.h"
#include "models/experiments/sites.h"
#include "models/experiments/svg_plot.h"
#include "models/nn/binary_io.h"
#include "models/policy/policy_registry.h"
#include "models/rl/fine_tune.h"
#include "models/sim/random.h"
#include "models/sim/scenarios.h"
#include "models/store/model_store.h"

namespace radsearch::experiments {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kBootstrapResamples = 2000;

// One experiment's contribution to the report.
struct Headline {
  std::string experiment, figure, paper, ours;
};

struct Section {
  std::string markdown;
  std::vector<Headline> headline;  // Rows of the report's summary table.
};

class Runner {
 public:
  explicit Runner(const ReproduceOptions& o) : o_(o) {}

  absl::Status Write(const std::string& name, const std::string& text) const {
    return nn::WriteFileAtomic(o_.out_dir + "/" + name, text);
  }
  void Progress(const std::string& line) const {
    if (o_.progress) o_.progress(line);
  }
  absl::StatusOr<Area> Layout(const std::string& name) const {
    return Area::FromLayoutFile(o_.layout_dir + "/" + name + ".txt");
  }
  int Runs(int full, int quick) const { return o_.quick ? quick : full; }

  absl::StatusOr<EvaluationSummary> Eval(const ScenarioGenerator& scenarios,
                                         const std::string& policy, int episodes,
                                         const PolicyOptions& po = {},
                                         bool estimate = false) const {
    EvaluationOptions eo;
    eo.policy = policy;
    eo.policy_options = po;
    eo.episodes = episodes;
    eo.seed = o_.seed;
    eo.threads = o_.threads;
    eo.search.estimate = estimate;
    return Evaluate(scenarios, eo);
  }

  // Paired single searches, with their paths (the trap tests).
  absl::StatusOr<std::vector<SearchRecord>> Searches(const Area& area, Cell start, Point source,
                                                     double intensity, const std::string& policy,
                                                     const PolicyOptions& po, int runs) const {
    absl::StatusOr<std::unique_ptr<Policy>> p = PolicyRegistry::Global().Create(policy, po);
    if (!p.ok()) return p.status();
    const TestScenarios scenarios(area, start, intensity, source);
    SearchOptions so;
    so.estimate = false;
    std::vector<SearchRecord> out;
    for (int i = 0; i < runs; ++i) {
      const std::uint64_t seed = DeriveSeed(o_.seed, static_cast<std::uint64_t>(i));
      absl::StatusOr<SearchRecord> r =
          RunSearch(area, scenarios.Generate(seed).spec, **p, seed, so);
      if (!r.ok()) return r.status();
      out.push_back(*std::move(r));
    }
    return out;
  }

  absl::StatusOr<Section> Search();
  absl::StatusOr<Section> GsTuning();
  absl::StatusOr<Section> Trap(bool second);
  absl::StatusOr<Section> Estimate();
  absl::StatusOr<Section> Sites();

  const ReproduceOptions& o_;
};

std::string Pct(double v) { return absl::StrFormat("%.1f %%", 100.0 * v); }

absl::StatusOr<Section> Runner::Search() {
  const int runs = Runs(200, 20);
  std::string csv =
      "area,intensity_cps,navigator,searches,mean_steps,ci95_lo,ci95_hi,"
      "failure_rate,mean_oracle_steps,stop_failure_rate,mean_stop_steps,wrong_stops\n";
  Section sec;
  std::string table =
      "| area | navigator | mean time at 400 cps | at 800 cps | failures at >= 800 cps | vs "
      "gradient "
      "(400 / 800 cps) | not stopped at >= 800 cps | moves to the stop at 800 cps |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const std::string layout : {"empty", "one-wall"}) {
    absl::StatusOr<Area> area = Layout(layout);
    if (!area.ok()) return area.status();
    LinePlot time{absl::StrCat("Mean search time, ", layout, " (paper Figure ",
                               layout == "empty" ? "8" : "9", ")"),
                  "source intensity (cps at 1 m)", "mean search time (moves, 95 % CI)", true};
    LinePlot fail{absl::StrCat("Failure rate, ", layout),
                  "source intensity (cps at 1 m)",
                  "failure rate (share of searches)",
                  true,
                  0.0,
                  1.0};
    std::map<std::string, std::map<double, double>> mean_at;
    std::map<std::string, std::pair<int, int>> high;          // failures, searches at >= 800 cps
    std::map<std::string, std::map<double, double>> stop_at;  // Mean moves to the rule's stop.
    std::map<std::string, int> unstopped;                     // Not stopped, at >= 800 cps.
    for (const std::string& nav : o_.navigators) {
      Series ts{nav}, fs{nav};
      for (int k = 0; k <= 9; ++k) {
        const double intensity = 50.0 * (1 << k);
        const TestScenarios scenarios(*area, {0, 0}, intensity);
        absl::StatusOr<EvaluationSummary> s = Eval(scenarios, nav, runs);
        if (!s.ok()) return s.status();
        std::vector<double> steps;
        std::vector<bool> found;
        for (const EpisodeOutcome& e : s->outcomes) {
          steps.push_back(e.steps);
          found.push_back(e.found);
        }
        const Interval ci = BootstrapMean(steps, 0.95, kBootstrapResamples, o_.seed);
        const double f = FailureRate(found);
        absl::StrAppendFormat(&csv, "%s,%.0f,%s,%d,%.3f,%.3f,%.3f,%.4f,%.3f,%.4f,%.3f,%d\n", layout,
                              intensity, nav, runs, ci.mean, ci.lo, ci.hi, f, s->mean_oracle_steps,
                              s->stop_failure_rate, s->mean_stop_steps, s->wrong_stops);
        stop_at[nav][intensity] = s->mean_stop_steps;
        ts.x.push_back(intensity);
        ts.y.push_back(ci.mean);
        ts.lo.push_back(ci.lo);
        ts.hi.push_back(ci.hi);
        fs.x.push_back(intensity);
        fs.y.push_back(f);
        mean_at[nav][intensity] = ci.mean;
        if (intensity >= 800) {
          high[nav].first += s->episodes - s->found;
          high[nav].second += s->episodes;
          unstopped[nav] += s->episodes - s->stopped;
        }
      }
      Progress(absl::StrCat("search: ", layout, " ", nav, " done"));
      time.series.push_back(ts);
      fail.series.push_back(fs);
    }
    for (const std::string& nav : o_.navigators) {
      const auto& m = mean_at[nav];
      const auto& g = mean_at["gradient"];
      const std::string vs = g.empty() ? "-"
                                       : absl::StrFormat("%.2f / %.2f", m.at(400.0) / g.at(400.0),
                                                         m.at(800.0) / g.at(800.0));
      // 500 and 1000 cps are not on the 50 * 2^k grid: the nearest rows are 400 and 800.
      absl::StrAppendFormat(
          &table, "| %s | %s | %.2f | %.2f | %s | %s | %s | %.2f |\n", layout, nav, m.at(400.0),
          m.at(800.0), Pct(static_cast<double>(high[nav].first) / high[nav].second), vs,
          Pct(static_cast<double>(unstopped[nav]) / high[nav].second), stop_at[nav].at(800.0));
    }
    if (mean_at.count("dqn") && mean_at.count("gradient")) {
      const bool wall = layout == "one-wall";
      sec.headline.push_back(
          {"search", absl::StrCat("dqn / gradient mean time, ", layout, ", 800 cps"),
           wall ? "about 0.5" : "at most 0.75",
           absl::StrFormat("%.2f", mean_at["dqn"][800.0] / mean_at["gradient"][800.0])});
      for (const std::string nav : {"dqn", "gradient"}) {
        sec.headline.push_back({"search", absl::StrCat(nav, " failures, ", layout, ", >= 800 cps"),
                                nav == std::string("dqn") ? (wall ? "about 5 %" : "< 2 %")
                                                          : (wall ? "> 30 %" : "< 2 %"),
                                Pct(static_cast<double>(high[nav].first) / high[nav].second)});
      }
    }
    RADSEARCH_RETURN_IF_ERROR(
        Write(absl::StrCat("search-time-", layout, ".svg"), RenderLinePlot(time)));
    RADSEARCH_RETURN_IF_ERROR(
        Write(absl::StrCat("search-failures-", layout, ".svg"), RenderLinePlot(fail)));
  }
  RADSEARCH_RETURN_IF_ERROR(Write("search.csv", csv));
  sec.markdown = absl::StrCat(
      "## search: mean search time and failure rate (paper Figures 8 and 9)\n\n", runs,
      " sources per intensity (50 * 2^k cps, k = 0..9), drawn uniformly over the free area, start "
      "(0, 0), the same sources for every navigator. Each search runs as the planner runs it, "
      "until its stopping rule fires or 100 moves. Time in moves (one 1 s measurement each) "
      "until the detector first stands on the source's node; a search that never does is a "
      "failure and counts at the 100-move limit. The last two columns are the stopping rule's: "
      "the share of searches it never ended, and the mean moves to its stop.\n\n",
      table,
      "\nThe paper: QL at least 25 % faster than GS without a wall and about 50 % faster with "
      "one; failures above 800 cps under 2 % (QL) and under 2 % (GS) without a wall, about 5 % "
      "(QL) and over 30 % (GS) with it.\n\n"
      "![](search-time-empty.svg)\n![](search-time-one-wall.svg)\n"
      "![](search-failures-empty.svg)\n![](search-failures-one-wall.svg)\n\nTable: "
      "`search.csv`.\n");
  return sec;
}

absl::StatusOr<Section> Runner::GsTuning() {
  const int runs = Runs(200, 20);
  const double qs[] = {0.03, 0.07, 0.16, 0.35, 0.80, 1.78};
  std::string csv = "area,q,t_moves,share_finished\n";
  std::string summary = "area,q,searches,mean_steps,failure_rate\n";
  std::string table = "| area | q | mean time | failures |\n|---|---|---|---|\n";
  std::vector<Headline> headline;
  for (const std::string layout : {"empty", "one-wall"}) {
    absl::StatusOr<Area> area = Layout(layout);
    if (!area.ok()) return area.status();
    LinePlot plot{
        absl::StrCat("Gradient search: share finished within t, ", layout, " (paper Figure A1)"),
        "t (moves)",
        "share of searches finished",
        false,
        0.0,
        1.0};
    const TestScenarios scenarios(*area, {0, 0}, 1000.0);
    double best_q = 0.0, best_steps = 1e300;
    for (double q : qs) {
      PolicyOptions po;
      po.settings["q"] = q;
      absl::StatusOr<EvaluationSummary> s = Eval(scenarios, "gradient", runs, po);
      if (!s.ok()) return s.status();
      Series series{absl::StrFormat("q = %.2f", q)};
      for (int t = 0; t <= 100; t += 2) {
        int done = 0;
        for (const EpisodeOutcome& e : s->outcomes) done += (e.found && e.steps <= t) ? 1 : 0;
        const double share = static_cast<double>(done) / s->episodes;
        absl::StrAppendFormat(&csv, "%s,%.2f,%d,%.4f\n", layout, q, t, share);
        series.x.push_back(t);
        series.y.push_back(share);
      }
      plot.series.push_back(series);
      absl::StrAppendFormat(&summary, "%s,%.2f,%d,%.3f,%.4f\n", layout, q, runs, s->mean_steps,
                            s->failure_rate);
      absl::StrAppendFormat(&table, "| %s | %.2f | %.2f | %s |\n", layout, q, s->mean_steps,
                            Pct(s->failure_rate));
      if (s->mean_steps < best_steps) {
        best_steps = s->mean_steps;
        best_q = q;
      }
    }
    headline.push_back({"gs-tuning", absl::StrCat("fastest q, ", layout),
                        layout == "empty" ? "0.16" : "0.35", absl::StrFormat("%.2f", best_q)});
    Progress(absl::StrCat("gs-tuning: ", layout, " done"));
    RADSEARCH_RETURN_IF_ERROR(
        Write(absl::StrCat("gs-tuning-", layout, ".svg"), RenderLinePlot(plot)));
  }
  RADSEARCH_RETURN_IF_ERROR(Write("gs-tuning.csv", csv));
  RADSEARCH_RETURN_IF_ERROR(Write("gs-tuning-summary.csv", summary));
  return Section{
      absl::StrCat(
          "## gs-tuning: the gradient search's temperature q (paper Figure A1)\n\n", runs,
          " searches at 1000 cps from (0, 0) per q.\n\n", table,
          "\nThe paper chose q = 0.16 without a wall and 0.35 with one (the defaults here).\n\n"
          "![](gs-tuning-empty.svg)\n![](gs-tuning-one-wall.svg)\n\nTables: `gs-tuning.csv`, "
          "`gs-tuning-summary.csv`.\n"),
      headline};
}

// Trap test 1 (walls of 0..8 m from the left border at y = 5, trapped below y = 4) or
// trap test 2 (the unseen double wall, trapped in the lower 60 %), with the fine-tuned
// model as an extra navigator in the second.
absl::StatusOr<Section> Runner::Trap(bool second) {
  const int runs = second ? Runs(100, 10) : Runs(20, 5);
  const Point source{0.2, 8.8};
  const double intensity = 1000.0;
  std::vector<std::pair<std::string, PolicyOptions>> navs;
  for (const std::string& n : o_.navigators) navs.push_back({n, {}});
  std::string extra;
  std::int64_t finetune_episodes = 0;
  if (second) {
    // The paper's 6,000-episode fine-tune on trap2, through the trainer's code.
    absl::StatusOr<Area> trap2 = Layout("trap2");
    if (!trap2.ok()) return trap2.status();
    const std::string store = o_.out_dir + "/trap2-finetune/store";
    std::error_code ec;
    std::filesystem::remove_all(o_.out_dir + "/trap2-finetune", ec);
    std::filesystem::create_directories(store, ec);
    std::filesystem::copy(PretrainedStoreDir() + "/" + kPaperModelName,
                          store + "/" + kPaperModelName, std::filesystem::copy_options::recursive,
                          ec);
    rl::FineTuneOptions fo;
    fo.store_dir = store;
    fo.base_model = kPaperModelName;
    fo.layouts = {*trap2};
    fo.episodes = o_.quick ? 200 : 6000;
    finetune_episodes = fo.episodes;
    fo.work_dir = o_.out_dir + "/trap2-finetune/train";
    fo.threads = o_.threads;
    fo.eval_searches = o_.quick ? 10 : 100;
    fo.job_id = "reproduce-trap2";
    const Clock::time_point t0 = Clock::now();
    absl::StatusOr<rl::FineTuneResult> ft = rl::FineTune(fo);
    if (!ft.ok()) return ft.status();
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    absl::StatusOr<nn::QNetwork> net = ModelStore(store).Load(ft->published);
    if (!net.ok()) return net.status();
    PolicyOptions po;
    po.network = std::make_shared<const nn::QNetwork>(*std::move(net));
    navs.push_back({"dqn-finetuned", po});
    extra = absl::StrFormat(
        "The fine-tuned model: %lld episodes from the shipped paper model dqn-10x10 (recipe "
        "`models/rl/configs/finetune-trap2.json`, seed %llu), %.0f s on this machine including "
        "its evaluation. It is not kept (the run folder `trap2-finetune/` is removed).\n\n",
        static_cast<long long>(fo.episodes),
        static_cast<unsigned long long>(rl::FineTuneRecipe().seed), seconds);
    Progress(absl::StrCat("trap2: fine-tuned in ", static_cast<int>(seconds), " s"));
  }
  const std::vector<std::string> layouts =
      second ? std::vector<std::string>{"trap2"}
             : std::vector<std::string>{"trap1-0m", "trap1-2m", "trap1-4m", "trap1-6m", "trap1-8m"};
  const int trap_rows = second ? 5 : 4;  // Trapped: y <= this.
  const std::string name = second ? "trap2" : "trap1";
  std::string csv = "layout,navigator,runs,mean_trapped_time,success_rate,mean_steps\n";
  std::string table =
      second ? "| navigator | relative trapped time | success | mean time |\n|---|---|---|---|\n"
             : "| navigator | 0 m | 2 m | 4 m | 6 m | 8 m |\n|---|---|---|---|---|---|\n";
  LinePlot plot{"Relative trapped time, trap test 1 (paper Figure 10)",
                "wall length (m)",
                "share of moves with y <= 4",
                false,
                0.0,
                1.0};
  std::map<std::string, std::string> rows;
  std::map<std::string, std::vector<double>> trapped_by;  // Per navigator, per layout.
  for (const auto& [nav, po] : navs) {
    Series series{nav};
    for (const std::string& layout : layouts) {
      absl::StatusOr<Area> area = Layout(layout);
      if (!area.ok()) return area.status();
      absl::StatusOr<std::vector<SearchRecord>> recs = Searches(
          *area, {0, 0}, source, intensity, nav == "dqn-finetuned" ? "dqn" : nav, po, runs);
      if (!recs.ok()) return recs.status();
      double trapped = 0.0, steps = 0.0;
      int found = 0;
      for (const SearchRecord& r : *recs) {
        trapped += TrappedTime(r.path, [trap_rows](Cell c) { return c.y <= trap_rows; });
        steps += r.search_time();
        found += r.found ? 1 : 0;
      }
      trapped /= runs;
      steps /= runs;
      trapped_by[nav].push_back(trapped);
      absl::StrAppendFormat(&csv, "%s,%s,%d,%.4f,%.4f,%.3f\n", layout, nav, runs, trapped,
                            static_cast<double>(found) / runs, steps);
      if (second) {
        absl::StrAppendFormat(&rows[nav], "| %s | %.3f | %d / %d | %.1f |\n", nav, trapped, found,
                              runs, steps);
      } else {
        absl::StrAppendFormat(&rows[nav], " %.3f |", trapped);
        series.x.push_back(std::stod(layout.substr(6)));
        series.y.push_back(trapped);
      }
      PathMap map{absl::StrFormat("%s, %s: first of %d searches (%s)", layout, nav, runs,
                                  recs->front().found ? "found" : "not found"),
                  *area, recs->front().path, source};
      RADSEARCH_RETURN_IF_ERROR(
          Write(absl::StrCat(name, "-path-", layout, "-", nav, ".svg"), RenderPathMap(map)));
    }
    if (!second) plot.series.push_back(series);
    Progress(absl::StrCat(name, ": ", nav, " done"));
  }
  for (const auto& [nav, po] : navs) {
    table += second ? rows[nav] : absl::StrCat("| ", nav, " |", rows[nav], "\n");
  }
  std::vector<Headline> headline;
  auto have = [&](const char* n) { return trapped_by.count(n) > 0; };
  if (second) {
    if (have("dqn"))
      headline.push_back({"trap2", "dqn relative trapped time", "1.0",
                          absl::StrFormat("%.2f", trapped_by["dqn"][0])});
    if (have("dqn-finetuned"))
      headline.push_back({"trap2",
                          absl::StrFormat("after a %lld-episode fine-tune (paper: 6,000)",
                                          static_cast<long long>(finetune_episodes)),
                          "0.63", absl::StrFormat("%.2f", trapped_by["dqn-finetuned"][0])});
    if (have("gradient"))
      headline.push_back(
          {"trap2", "gradient", "0.999", absl::StrFormat("%.3f", trapped_by["gradient"][0])});
    if (have("oracle"))
      headline.push_back({"trap2", "oracle (the shortest path's own share)", "-",
                          absl::StrFormat("%.2f", trapped_by["oracle"][0])});
  } else {
    if (have("dqn")) {
      const auto& d = trapped_by["dqn"];
      headline.push_back(
          {"trap1", "dqn relative trapped time, no wall", "0.27", absl::StrFormat("%.2f", d[0])});
      headline.push_back({"trap1", "dqn, walls of 2-8 m (mean)", "about 0.46",
                          absl::StrFormat("%.2f", (d[1] + d[2] + d[3] + d[4]) / 4)});
    }
    if (have("gradient")) {
      const auto& g = trapped_by["gradient"];
      headline.push_back({"trap1", "gradient, 0 m -> 8 m", "0.5 -> 0.9",
                          absl::StrFormat("%.2f -> %.2f", g[0], g[4])});
    }
    if (have("oracle"))
      headline.push_back({"trap1", "oracle, no wall (the shortest path's own share)", "-",
                          absl::StrFormat("%.2f", trapped_by["oracle"][0])});
  }
  RADSEARCH_RETURN_IF_ERROR(Write(name + ".csv", csv));
  if (second) {
    std::error_code ec;
    std::filesystem::remove_all(o_.out_dir + "/trap2-finetune", ec);
  }
  std::string images;
  if (!second) {
    RADSEARCH_RETURN_IF_ERROR(Write("trap1.svg", RenderLinePlot(plot)));
    images = "![](trap1.svg)\n\nExample paths (8 m wall): ";
    for (const auto& [nav, po] : navs) {
      absl::StrAppend(&images, "![](trap1-path-trap1-8m-", nav, ".svg) ");
    }
  } else {
    images = "Example paths: ";
    for (const auto& [nav, po] : navs)
      absl::StrAppend(&images, "![](trap2-path-trap2-", nav, ".svg) ");
  }
  if (second) {
    return Section{
        absl::StrCat(
            "## trap2: the unseen double wall (paper Figure 11)\n\n", runs,
            " searches from (0, 0), source at (0.2, 8.8), 1000 cps; trapped = the share of moves "
            "in "
            "the lower 60 % of the area (y <= 5).\n\n",
            extra, table,
            "\nThe paper: its Q-network stays trapped (1.0) until fine-tuned (0.63 after 6,000 "
            "episodes); the gradient search 0.999.\n\n",
            images, "\n\nTable: `trap2.csv`.\n"),
        headline};
  }
  return Section{
      absl::StrCat(
          "## trap1: walls from the left border (paper Figure 10)\n\n", runs,
          " searches per wall length from (0, 0), source at (0.2, 8.8), 1000 cps; trapped = the "
          "share of moves with y <= 4.\n\n",
          table,
          "\nThe paper: QL 0.27 without a wall and about 0.46 with walls of 2-8 m; GS from 0.5 to "
          "0.9.\n\n",
          images, "\n\nTable: `trap1.csv`.\n"),
      headline};
}

absl::StatusOr<Section> Runner::Estimate() {
  const int runs = Runs(20, 4);
  const double coords[] = {1.7, 4.6, 7.5};
  std::vector<std::string> navs = {"dqn", "gradient", "uniform1", "uniform2", "uniform3"};
  for (const std::string& n : o_.navigators) {
    if (n != "oracle" && std::find(navs.begin(), navs.end(), n) == navs.end()) navs.push_back(n);
  }
  const std::map<std::string, std::string> paper = {{"dqn", "15.82 | 0.057 | 0.064 | 6.3 %"},
                                                    {"gradient", "33.63 | 0.090 | 0.101 | 6.5 %"},
                                                    {"uniform1", "28 | 0.082 | 0.134 | 5.0 %"},
                                                    {"uniform2", "37 | 0.024 | 0.026 | 3.1 %"},
                                                    {"uniform3", "54 | 0.013 | 0.011 | 1.7 %"}};
  absl::StatusOr<Area> area = Layout("empty");
  if (!area.ok()) return area.status();
  std::vector<Headline> headline;
  std::string csv =
      "navigator,source_x,source_y,runs,mean_steps,estimates_with_signal,"
      "error_x_m,error_y_m,error_intensity\n";
  std::string table =
      "| navigator | mean time | x error (m) | y error (m) | intensity error | paper: time | x | "
      "y | intensity |\n|---|---|---|---|---|---|---|---|---|\n";
  std::string per_source = "| navigator |";
  for (double y : coords) {
    for (double x : coords) absl::StrAppendFormat(&per_source, " (%.1f, %.1f) |", x, y);
  }
  per_source += "\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& nav : navs) {
    double t = 0, ex = 0, ey = 0, ei = 0;
    absl::StrAppend(&per_source, "| ", nav, " |");
    for (double y : coords) {
      for (double x : coords) {
        const TestScenarios scenarios(*area, {0, 0}, 500.0, Point{x, y});
        absl::StatusOr<EvaluationSummary> s = Eval(scenarios, nav, runs, {}, /*estimate=*/true);
        if (!s.ok()) return s.status();
        absl::StrAppendFormat(&csv, "%s,%.1f,%.1f,%d,%.3f,%d,%.4f,%.4f,%.4f\n", nav, x, y, runs,
                              s->mean_steps, s->estimates_with_signal, s->mean_error_x,
                              s->mean_error_y, s->mean_error_intensity);
        absl::StrAppendFormat(&per_source, " %.2f |", s->mean_steps);
        t += s->mean_steps / 9;
        ex += s->mean_error_x / 9;
        ey += s->mean_error_y / 9;
        ei += s->mean_error_intensity / 9;
      }
    }
    per_source += "\n";
    if (nav == "dqn" || nav == "gradient") {
      headline.push_back({"estimate", nav + " mean search time, 9 sources, 500 cps",
                          nav == "dqn" ? "15.82" : "33.63", absl::StrFormat("%.2f", t)});
    }
    if (nav == "dqn") {
      headline.push_back({"estimate", "dqn x / y error (m), intensity error",
                          "0.057 / 0.064, 6.3 %",
                          absl::StrFormat("%.3f / %.3f, %s", ex, ey, Pct(ei))});
    }
    const auto p = paper.find(nav);
    absl::StrAppendFormat(&table, "| %s | %.2f | %.3f | %.3f | %s | %s |\n", nav, t, ex, ey,
                          Pct(ei), p == paper.end() ? "- | - | - | -" : p->second);
    Progress(absl::StrCat("estimate: ", nav, " done"));
  }
  RADSEARCH_RETURN_IF_ERROR(Write("estimate.csv", csv));
  return Section{
      absl::StrCat(
          "## estimate: localisation after the search (paper Table 1)\n\n"
          "No wall, 500 cps, start (0, 0), sources at x, y in {1.7, 4.6, 7.5} (a 3 x 3 spread: the "
          "paper shows its nine positions only as a picture), ",
          runs,
          " searches each; after each search the maximum-likelihood estimate of position and "
          "intensity from all its measurements. Errors are mean absolute errors over searches "
          "with a signal, averaged over the nine positions.\n\n",
          table, "\nMean search time per source position (moves):\n\n", per_source,
          "\nThe paper's per-source times t1..t9 (its numbering of a pictured layout, not mapped "
          "to "
          "these positions): QL 7.85 16.70 22.35 6.90 15.70 17.75 15.65 16.75 22.70; GS 11.2 17.2 "
          "31.3 17.85 21.15 52.1 38.8 37.0 76.05.\n\n"
          "Table: `estimate.csv` (one row per navigator and source position).\n"),
      headline};
}

absl::StatusOr<Section> Runner::Sites() {
  SitesOptions so;
  so.seed = o_.seed;
  so.quick = o_.quick;
  so.threads = o_.threads;
  so.progress = o_.progress;
  so.navigators = o_.navigators;  // With the fixed scans, which need no model.
  for (const std::string scan : {"uniform1", "uniform2", "uniform3"}) {
    if (std::find(so.navigators.begin(), so.navigators.end(), scan) == so.navigators.end()) {
      so.navigators.insert(so.navigators.end() - (so.navigators.back() == "oracle" ? 1 : 0), scan);
    }
  }
  absl::StatusOr<SitesReport> r = RunSites(so);
  if (!r.ok()) return r.status();
  for (const auto& [name, text] : r->files) RADSEARCH_RETURN_IF_ERROR(Write(name, text));
  return Section{r->markdown, {}};
}

}  // namespace

const std::vector<std::string>& ExperimentNames() {
  static const std::vector<std::string> names = {"search", "gs-tuning", "trap1",
                                                 "trap2",  "estimate",  "sites"};
  return names;
}

absl::Status Reproduce(const ReproduceOptions& options) {
  const auto& names = ExperimentNames();
  if (!options.only.empty() && std::find(names.begin(), names.end(), options.only) == names.end()) {
    return absl::InvalidArgumentError(absl::StrCat("unknown experiment '", options.only,
                                                   "'; experiments: ", absl::StrJoin(names, ", ")));
  }
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) return absl::InvalidArgumentError(absl::StrCat("cannot create ", options.out_dir));
  Runner runner(options);
  const Clock::time_point t0 = Clock::now();
  std::string body;
  std::string summary =
      "## Headline: ours beside the paper\n\n| experiment | figure | paper | ours |\n"
      "|---|---|---|---|\n";
  for (const std::string& name : names) {
    if (!options.only.empty() && options.only != name) continue;
    const Clock::time_point t = Clock::now();
    absl::StatusOr<Section> s = name == "search"      ? runner.Search()
                                : name == "gs-tuning" ? runner.GsTuning()
                                : name == "trap1"     ? runner.Trap(false)
                                : name == "trap2"     ? runner.Trap(true)
                                : name == "estimate"  ? runner.Estimate()
                                                      : runner.Sites();
    if (!s.ok()) return s.status();
    for (const Headline& h : s->headline) {
      absl::StrAppend(&summary, "| ", h.experiment, " | ", h.figure, " | ", h.paper, " | ", h.ours,
                      " |\n");
    }
    absl::StrAppendFormat(&body, "%s\nRun time: %.0f s.\n\n", s->markdown,
                          std::chrono::duration<double>(Clock::now() - t).count());
  }
  std::string model = "unknown";
  if (absl::StatusOr<ModelVersion> v = ModelStore(PretrainedStoreDir()).Find(kDefaultModelName);
      v.ok()) {
    model =
        absl::StrCat(v->name, "/", v->version, " (created ", v->metadata.value("created", ""), ")");
  }
  const std::string header = absl::StrFormat(
      "# radsearch: the paper's experiments reproduced\n\n"
      "Command: `%s`  \nSeed: %llu%s  \nModel: %s  \nMachine: %s  \nTotal run time: %.0f s\n\n"
      "The figures are exact for this machine's CPU. A build for its CPU (`-march=native`, the "
      "default) vectorises its sums for it, so on another CPU they may round differently; a "
      "near-tie between two moves can then break the other way, and a row can move within its "
      "interval.\n\n"
      "Navigators: %s. `oracle` walks the shortest path to the true source (the lower bound); "
      "`dqn` is the shipped default model (dqn-sites, learned from bayes; the paper's QL is "
      "dqn-10x10); `gradient` the paper's GS; `bayes` the "
      "Bayesian planner. Every navigator meets the same sources (paired by seed).\n\n",
      options.command, static_cast<unsigned long long>(options.seed),
      options.quick ? " (--quick: reduced runs, not the full protocol)" : "", model,
      MachineDescription(), std::chrono::duration<double>(Clock::now() - t0).count(),
      absl::StrJoin(options.navigators, ", "));
  return nn::WriteFileAtomic(options.out_dir + "/REPORT.md", header + summary + "\n" + body);
}

}  // namespace radsearch::experiments
