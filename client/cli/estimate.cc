// radsearch estimate: a survey's final estimate from its log, with no planner.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/cli/cli_common.h"
#include "client/cli/command.h"
#include "client/survey_log.h"
#include "common/command_line.h"
#include "models/estimate/running_estimator.h"
#include "models/estimate/source_plane.h"
#include "models/eval/search_json.h"
#include "models/eval/text_map.h"
#include "models/policy/dqn_policy.h"
#include "models/policy/policy_registry.h"
#include "models/session/search_session.h"
#include "models/store/model_store.h"

namespace radsearch::client {
namespace {

struct EstimateFlags {
  std::string input = "-";
  std::string layout = "empty";
  double background = 25.0;
  double background_uncertainty = 0.0;
  std::vector<double> intensity_range;
  double dwell = 1.0;
  bool json = false;
};

// The posterior a survey's session kept: bayes's (no model), a whole-area model's source
// plane, or a detector-window model's, which the session also took its estimate from.
enum class SurveyPosterior { kBayes, kSourcePlane, kWindow };

// Which one the model a log is pinned to kept, read from the shipped store (a model not found
// there is taken as a whole-area one, as every model before the detector window was).
SurveyPosterior PosteriorOf(const std::optional<PinnedModel>& pinned) {
  if (!pinned) return SurveyPosterior::kBayes;
  const ModelStore store(PretrainedStoreDir());
  absl::StatusOr<ModelVersion> v = store.Find(pinned->model, pinned->version);
  absl::StatusOr<nn::QNetwork> net = v.ok() ? store.Load(*v) : v.status();
  return net.ok() && net->spec().view == nn::InputView::kDetectorWindow
             ? SurveyPosterior::kWindow
             : SurveyPosterior::kSourcePlane;
}

// The background a session told `background_cps` to within `uncertainty` learns from `walk`,
// as the planner gives it to its estimates (Policy::LearnedBackground): from the posterior the
// survey's navigator kept (the weights do not change it).
absl::StatusOr<double> LearnedBackground(const Area& area, const SearchState& walk,
                                         double background_cps, double uncertainty,
                                         const std::vector<double>& range, SurveyPosterior kind) {
  if (kind == SurveyPosterior::kWindow) {
    SourcePosterior posterior(area, DqnPolicy::WindowPosterior(background_cps, uncertainty));
    for (const Measurement& m : walk.history()) posterior.Observe(m);
    return posterior.BackgroundMean();
  }
  if (kind == SurveyPosterior::kSourcePlane) {
    SourcePlane plane;
    plane.Reset(area, background_cps, uncertainty);
    plane.CatchUp(walk);
    return plane.BackgroundMean();
  }
  PolicyOptions options;
  if (range.size() == 2) {
    options.min_intensity_cps = range[0];
    options.max_intensity_cps = range[1];
  }
  absl::StatusOr<std::unique_ptr<Policy>> bayes = PolicyRegistry::Global().Create("bayes", options);
  if (!bayes.ok()) return bayes.status();
  SearchSetup setup;
  setup.start = walk.history().front().position;
  setup.background_cps = background_cps;
  setup.background_uncertainty = uncertainty;
  if (absl::Status s = (*bayes)->Reset(area, setup); !s.ok()) return s;
  return (*bayes)->LearnedBackground(walk).value_or(background_cps);
}

// The estimate a survey ends with, from its measurements alone and without a planner: the same
// fit the planner makes at EndSearch (the running estimate, then RefineEstimate). The
// background, how well it is known and the intensity range are a log's own unless given; a
// background known only roughly is learned from the counts, as the survey's session did.
int Estimate(const EstimateFlags& f, bool background_given, bool uncertainty_given,
             bool range_given) {
  absl::StatusOr<Area> area = LoadLayout(f.layout, ShippedLayoutDir());
  if (!area.ok()) return Fail(area.status());
  std::ifstream file;
  if (f.input != "-") {
    file.open(f.input);
    if (!file) {
      return Fail(absl::Status(absl::ErrnoToStatusCode(errno),
                               absl::StrCat("cannot read ", f.input, ": ", strerror(errno))));
    }
  }
  const std::string name = f.input == "-" ? "standard input" : f.input;
  absl::StatusOr<SurveyRecord> record =
      ReadSurvey(f.input == "-" ? std::cin : file, name, *area, f.dwell);
  if (!record.ok()) return Fail(record.status());
  if (!record->walk.started()) {
    return Fail(absl::InvalidArgumentError(absl::StrCat(name, " holds no measurements")));
  }
  if (record->dropped_unfinished_line) {
    std::fprintf(stderr, "%s: dropped its last line, which a crash cut short\n", name.c_str());
  }
  const std::optional<SurveySettings>& logged = record->settings;
  RunningEstimatorOptions o;
  const double told = background_given || !logged ? f.background : logged->background_cps;
  const double uncertainty =
      uncertainty_given || !logged ? f.background_uncertainty : logged->background_uncertainty;
  const std::vector<double> range =
      range_given || !logged ? f.intensity_range : logged->intensity_range;
  if (range.size() == 2) {
    if (range[0] >= range[1]) {
      return Fail(absl::InvalidArgumentError(
          absl::StrCat("the intensity range needs MIN < MAX, got ", range[0], ",", range[1])));
    }
    o.min_intensity_cps = range[0];
    o.max_intensity_cps = range[1];
  }
  o.background_cps = told;
  const SurveyPosterior kind = PosteriorOf(record->pinned);
  if (uncertainty > 0.0) {
    absl::StatusOr<double> learned =
        LearnedBackground(*area, record->walk, told, uncertainty, range, kind);
    if (!learned.ok()) return Fail(learned.status());
    o.background_cps = *learned;
  }
  RunningEstimate running;
  if (kind == SurveyPosterior::kWindow) {
    SourcePosterior posterior(*area, DqnPolicy::WindowPosterior(told, uncertainty));
    for (const Measurement& m : record->walk.history()) posterior.Observe(m);
    running = EstimateFromPosterior(posterior, record->walk.position(), o);
  } else {
    running = EstimateRunning(CandidateGrid(*area), record->walk, o);
  }
  absl::StatusOr<SourceEstimate> e = RefineEstimate(*area, record->walk.history(), o, &running);
  if (!e.ok()) return Fail(e.status());
  const int count = record->walk.steps() + 1;
  if (f.json) {
    PrintJson({{"measurements", count},
               {"background_cps", o.background_cps},
               {"told_background_cps", told},
               {"background_uncertainty", uncertainty},
               {"intensity_range", range.size() == 2 ? nlohmann::json(range) : nullptr},
               {"dropped_unfinished_line", record->dropped_unfinished_line},
               {"estimate", EstimateToJson(*e)}});
    return 0;
  }
  MapMarks marks;
  marks.path = record->walk.history();
  marks.estimate = *e;
  std::printf("%s", DrawSearchMap(*area, marks).c_str());
  const std::string background =
      uncertainty > 0.0 ? absl::StrFormat("%.1f cps learned from the counts (told %g cps)",
                                          o.background_cps, told)
                        : absl::StrFormat("%g cps", o.background_cps);
  std::printf(
      "%d measurements of %s, background %s, intensity range %s\n", count, name.c_str(),
      background.c_str(),
      range.size() == 2 ? absl::StrCat(range[0], "-", range[1], " cps").c_str() : "default");
  PrintFinalEstimate(*e);
  return 0;
}

}  // namespace

Command AddEstimateCommand(CLI::App& tool) {
  auto f = std::make_shared<EstimateFlags>();
  CLI::App* estimate = tool.add_subcommand(
      "estimate",
      "estimate the source from a survey's measurements, here and without a planner: the fit "
      "the planner ends a survey with, e.g. from a survey's --log once it is over");
  estimate
      ->add_option("file", f->input,
                   "a survey's --log FILE, or lines of X,Y COUNTS [DWELL] in the walk's order; - "
                   "or none: standard input")
      ->capture_default_str();
  estimate->add_option("--layout", f->layout, LayoutHelp("the area surveyed"))
      ->capture_default_str();
  CLI::Option* estimate_background =
      estimate->add_option("--background", f->background, "background rate, cps")
          ->default_str("the log's, else 25")
          ->check(Positive());
  CLI::Option* estimate_range =
      estimate
          ->add_option("--intensity-range", f->intensity_range,
                       "MIN,MAX cps the source's intensity is known to lie in; default: the "
                       "log's, else none")
          ->delimiter(',')
          ->expected(2)
          ->check(Positive());
  CLI::Option* estimate_uncertainty =
      estimate
          ->add_option("--background-uncertainty", f->background_uncertainty,
                       "how well the background is known, as for survey: above 0 it is learned "
                       "from the counts, as the survey's session learned it")
          ->default_str("the log's, else 0")
          ->check(CLI::Range(0.0, 1.0));
  estimate->add_option("--dwell", f->dwell, "seconds of a measurement whose line gives no DWELL")
      ->capture_default_str()
      ->check(Positive());
  estimate->add_flag("--json", f->json, "print the estimate as JSON");
  estimate->footer(
      "A log's first line names the area and the settings of its survey: another area is "
      "refused, and its background, background uncertainty and intensity range are used unless "
      "given here. A last line "
      "that a crash cut short is dropped, as a survey started again with the log drops it. "
      "Example: radsearch estimate --layout one-wall walk.log");

  return {estimate, [f, estimate_background, estimate_uncertainty,
                     estimate_range](const server::ClientCredentials&) {
            return Estimate(*f, estimate_background->count() > 0, estimate_uncertainty->count() > 0,
                            estimate_range->count() > 0);
          }};
}

}  // namespace radsearch::client
