#include "models/experiments/sites.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/status_macros.h"
#include "models/eval/evaluator.h"
#include "models/experiments/svg_plot.h"
#include "models/sim/random.h"
#include "models/sim/scenarios.h"
#include "models/sim/site_layouts.h"

namespace radsearch::experiments {
namespace {

constexpr double kSiteIntensityCps = 1000.0;
constexpr double kMissRadius = 1.0;  // A stop this close to the source is not a miss.
// The fixed scans run on areas up to this side only: on larger ones nearly every search runs
// its whole step limit (8 x the side), and each move's running estimate grows with the
// nodes visited.
constexpr int kMaxScanSide = 32;

// What a navigator did over a set of searches.
struct Tally {
  int searches = 0;
  int found = 0;
  int wrong_stops = 0;
  int missed = 0;  // Neither found nor stopped within kMissRadius of the source.
  double steps = 0.0;
  double oracle_steps = 0.0;
  std::string unavailable;  // Why the navigator cannot search these areas.

  void Add(const EvaluationSummary& s) {
    for (const EpisodeOutcome& e : s.outcomes) {
      ++searches;
      found += e.found ? 1 : 0;
      wrong_stops += e.stopped && !e.stopped_on_source ? 1 : 0;
      missed += !e.found && !(e.stopped && e.stop_distance < kMissRadius) ? 1 : 0;
      steps += e.steps;
      oracle_steps += e.oracle_steps;
    }
  }
  double Ratio() const { return oracle_steps > 0.0 ? steps / oracle_steps : 0.0; }
  double Failures() const { return searches > 0 ? 1.0 - static_cast<double>(found) / searches : 0; }
  double Missed() const { return searches > 0 ? static_cast<double>(missed) / searches : 0.0; }
  // One row of sites.csv.
  std::string CsvRow(const std::string& family, int size, const std::string& nav,
                     int layouts) const {
    return absl::StrFormat("%s,%d,%s,%d,%d,%.3f,%.3f,%.4f,%.4f,%d,%.4f\n", family, size, nav,
                           layouts, searches, steps / searches, oracle_steps / searches, Ratio(),
                           Failures(), wrong_stops, Missed());
  }
  // "1.23x, 0.5 %" or "n/a".
  std::string Summary() const {
    if (!unavailable.empty()) return "n/a";
    return absl::StrFormat("%.2fx, %.1f %%", Ratio(), 100.0 * Failures());
  }
};

// Runs `scenarios` for one navigator; an area it cannot search leaves the tally
// unavailable with the reason.
absl::Status Run(const ScenarioGenerator& scenarios, const std::string& navigator, int searches,
                 int max_steps, std::uint64_t seed, int threads, Tally* tally) {
  EvaluationOptions eo;
  eo.policy = navigator;
  eo.episodes = searches;
  eo.seed = seed;
  eo.threads = threads;
  eo.search.env.max_steps = max_steps;
  absl::StatusOr<EvaluationSummary> s = Evaluate(scenarios, eo);
  if (absl::IsInvalidArgument(s.status())) {  // The navigator refuses the area.
    tally->unavailable = std::string(s.status().message());
    return absl::OkStatus();
  }
  if (!s.ok()) return s.status();
  tally->Add(*s);
  return absl::OkStatus();
}

std::string Met(bool met) { return met ? "met" : "**not met**"; }

// "\nn/a: dqn: why.\n" per navigator that showed n/a.
std::string NotesOf(const std::map<std::string, std::string>& unavailable) {
  std::string out;
  for (const auto& [nav, why] : unavailable)
    absl::StrAppend(&out, "\nn/a, ", nav, ": ", why, ".\n");
  return out;
}

}  // namespace

absl::StatusOr<SitesReport> RunSites(const SitesOptions& o) {
  SitesReport out;
  const int layouts_per = o.quick ? 1 : 2;
  std::string csv =
      "family,size,navigator,layouts,searches,mean_steps,mean_oracle_steps,ratio,failure_rate,"
      "wrong_stops,missed_rate\n";
  std::string table =
      absl::StrCat("| family | size | ", absl::StrJoin(o.navigators, " | "), " |\n|---|---|");
  for (size_t i = 0; i < o.navigators.size(); ++i) table += "---|";
  table += "\n";
  std::map<std::pair<SiteFamily, int>, Tally> bayes;
  std::map<std::string, std::string> unavailable;  // Why a navigator shows n/a (the first).
  LinePlot failures{"bayes: failures by site family and size",
                    "nodes a side",
                    "failures (share of searches)",
                    false,
                    0.0,
                    std::nullopt};
  for (const SiteFamily family : AllSiteFamilies()) {
    const std::string name = SiteFamilyName(family);
    LinePlot ratio{absl::StrCat("Search time over the oracle's, ", name, " sites, 1000 cps"),
                   "nodes a side",
                   "mean search time / oracle's",
                   false,
                   0.0,
                   std::nullopt};
    std::map<std::string, Series> series;
    Series bayes_failures{name};
    for (const int size : o.sizes) {
      if (o.quick && size > 32) continue;
      const int searches = o.quick ? 3 : (size >= 64 ? 5 : 15);
      std::map<std::string, Tally> tallies;
      for (int k = 0; k < layouts_per; ++k) {
        // Layout seeds drawn from the run's seed: never a layout the tuning saw.
        const std::uint64_t layout_seed =
            DeriveSeed(o.seed, 0x517e5000u + 1000u * static_cast<std::uint64_t>(family) +
                                   10u * static_cast<std::uint64_t>(size) + k);
        absl::StatusOr<Area> area = GenerateSite({family, size, size, layout_seed});
        if (!area.ok()) return area.status();
        const TestScenarios scenarios(*area, {0, 0}, kSiteIntensityCps);
        for (const std::string& nav : o.navigators) {
          Tally& t = tallies[nav];
          if (size > kMaxScanSide && nav.rfind("uniform", 0) == 0) {
            t.unavailable =
                "not run on areas over 32 a side, where nearly every scan runs its whole step "
                "limit";
          }
          if (!t.unavailable.empty()) continue;
          RADSEARCH_RETURN_IF_ERROR(
              Run(scenarios, nav, searches, 8 * size, DeriveSeed(layout_seed, 1), o.threads, &t));
        }
      }
      absl::StrAppend(&table, "| ", name, " | ", size, " |");
      for (const std::string& nav : o.navigators) {
        const Tally& t = tallies[nav];
        absl::StrAppend(&table, " ", t.Summary(), " |");
        if (!t.unavailable.empty()) unavailable.try_emplace(nav, t.unavailable);
        if (t.unavailable.empty()) {
          csv += t.CsvRow(name, size, nav, layouts_per);
          Series& s = series.try_emplace(nav, nav).first->second;
          s.x.push_back(size);
          s.y.push_back(t.Ratio());
        }
      }
      table += "\n";
      bayes[{family, size}] = tallies["bayes"];
      bayes_failures.x.push_back(size);
      bayes_failures.y.push_back(tallies["bayes"].Failures());
      if (o.progress) o.progress(absl::StrCat("sites: ", name, " ", size, " done"));
    }
    for (const std::string& nav : o.navigators) {
      if (series.count(nav)) ratio.series.push_back(series[nav]);
    }
    failures.series.push_back(bayes_failures);
    out.files[absl::StrCat("sites-", name, ".svg")] = RenderLinePlot(ratio);
  }
  out.files["sites-failures.svg"] = RenderLinePlot(failures);

  // RAD-A2C-like scenes: every navigator that takes a 20 x 20 area, 120 moves.
  const int scene_searches = o.quick ? 6 : 200;
  std::string scenes_table =
      "| navigator | time / oracle's | failures | missed |\n|---|---|---|---|\n";
  Tally scene_bayes;
  for (const std::string& nav : o.navigators) {
    Tally t;
    RADSEARCH_RETURN_IF_ERROR(
        Run(RadA2cScenes(), nav, scene_searches, 120, DeriveSeed(o.seed, 0x7ada), o.threads, &t));
    if (!t.unavailable.empty()) continue;
    absl::StrAppendFormat(&scenes_table, "| %s | %.2fx | %.1f %% | %.1f %% |\n", nav, t.Ratio(),
                          100.0 * t.Failures(), 100.0 * t.Missed());
    csv += t.CsvRow("rad-a2c", 20, nav, scene_searches);  // Each scene its own layout.
    if (nav == "bayes") scene_bayes = t;
  }
  if (o.progress) o.progress("sites: rad-a2c scenes done");

  // Strong sources on the paper's empty area, bayes against the oracle.
  const int strong_searches = o.quick ? 6 : 200;
  std::string strong_table = "| intensity | bayes time / oracle's | failures |\n|---|---|---|\n";
  std::map<double, Tally> strong;
  for (const double intensity : {1e5, 1e6, 1e7}) {
    Tally& t = strong[intensity];
    RADSEARCH_RETURN_IF_ERROR(Run(TestScenarios(Area::Empty(10, 10), {0, 0}, intensity), "bayes",
                                  strong_searches, 100, DeriveSeed(o.seed, 0x5770), o.threads, &t));
    absl::StrAppendFormat(&strong_table, "| %.0e cps | %.2fx | %.1f %% |\n", intensity, t.Ratio(),
                          100.0 * t.Failures());
    csv += t.CsvRow(absl::StrFormat("strong-%.0e", intensity), 10, "bayes", 1);
  }
  if (o.progress) o.progress("sites: strong sources done");
  out.files["sites.csv"] = csv;

  // The goals, bayes's figures against them.
  auto goal = [&out](const std::string& what, const std::string& bound, const std::string& got,
                     bool met) {
    out.goals.push_back({what, bound, got, Met(met)});
  };
  for (const SiteFamily family : AllSiteFamilies()) {
    const std::string name = SiteFamilyName(family);
    const bool floor = family == SiteFamily::kBuildingFloor;
    const bool timed = family != SiteFamily::kWarehouse;
    for (const int size : o.sizes) {
      if (!bayes.count({family, size})) continue;
      const Tally& t = bayes[{family, size}];
      goal(absl::StrCat(name, " ", size, " x ", size, ": failures"), "<= 1 %",
           absl::StrFormat("%.1f %% (%d / %d)", 100.0 * t.Failures(), t.searches - t.found,
                           t.searches),
           t.Failures() <= 0.01);
      if (timed) {
        const double bound = floor ? 2.0 : 1.3;
        goal(absl::StrCat(name, " ", size, " x ", size, ": time / oracle's"),
             absl::StrFormat("<= %.1fx", bound), absl::StrFormat("%.2fx", t.Ratio()),
             t.Ratio() <= bound);
      }
    }
  }
  goal("RAD-A2C-like scenes: failures", "<= 1 %",
       absl::StrFormat("%.1f %%", 100.0 * scene_bayes.Failures()), scene_bayes.Failures() <= 0.01);
  goal("RAD-A2C-like scenes: time / oracle's", "<= 1.2x",
       absl::StrFormat("%.2fx", scene_bayes.Ratio()), scene_bayes.Ratio() <= 1.2);
  for (const auto& [intensity, t] : strong) {
    goal(absl::StrFormat("empty 10 x 10 at %.0e cps: time / oracle's", intensity), "<= 1.1x",
         absl::StrFormat("%.2fx", t.Ratio()), t.Ratio() <= 1.1);
  }

  std::string goals = "| goal (bayes) | bound | measured | |\n|---|---|---|---|\n";
  for (const auto& row : out.goals)
    absl::StrAppend(&goals, "| ", absl::StrJoin(row, " | "), " |\n");
  out.markdown = absl::StrCat(
      "## sites: real-site layouts, RAD-A2C-like scenes, strong sources\n\n",
      "Layouts from `radsearch-lab layouts` (", layouts_per,
      " per family and size, seeded from the run's seed), start in the corner (0, 0), ",
      kSiteIntensityCps,
      " cps, background 25 cps, step limit 8 x the side, sources uniform over the free area; "
      "the same sources for every navigator. Each cell: mean search time over the oracle's "
      "(moves to the source's node, a failure counting at the limit) and the failures "
      "(searches that never stood on the source's node, wrong stops of the stopping rule "
      "next to it included).\n\n",
      table, NotesOf(unavailable),
      "\nRAD-A2C-like scenes (20 x 20, 0-7 obstacles, 1e5-1e6 cps, background 10-51 cps, start "
      "at least 10 m from the source, 120 moves; ",
      scene_searches, " scenes). Missed: neither found nor stopped within 1 m.\n\n", scenes_table,
      "\nStrong sources, empty 10 x 10 area, start (0, 0), 100 moves, ", strong_searches,
      " searches each:\n\n", strong_table, "\nThe goals:\n\n", goals,
      "\nTable: `sites.csv`. Plots: `sites-<family>.svg` (time over the oracle's by size, every "
      "navigator), `sites-failures.svg` (bayes).\n");
  return out;
}

}  // namespace radsearch::experiments
