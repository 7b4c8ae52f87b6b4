// radsearch survey: a real detector's measurements, one per line, against the planner.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/cli/cli_common.h"
#include "client/cli/command.h"
#include "client/line_detector.h"
#include "client/survey_log.h"
#include "common/command_line.h"
#include "models/eval/search_json.h"
#include "server/common/proto_convert.h"

namespace radsearch::client {
namespace {

struct SurveyFlags {
  PlanFlags plan;
  double dwell = 1.0;
  std::string log;
};

// Every setting the planner's answers depend on, for the first line of the survey's log: a
// log is replayed only into the survey it came from.
SurveySettings SettingsOf(const PlanFlags& f, const Area& area, Cell start) {
  SurveySettings s;
  s.area_hash = area.Hash();
  s.start = start;
  s.policy = f.policy;
  s.model = f.model;
  s.model_version = f.model_version;
  s.seed = f.seed;
  s.background_cps = f.background;
  s.background_uncertainty = f.background_uncertainty;
  s.max_steps = f.max_steps;
  s.intensity_range = f.intensity_range;
  return s;
}

// Why a survey ended, from the planner's last answer.
const char* SurveyEnd(const v1::Guidance& last) {
  if (!last.search_ended()) return "the input ended";
  return last.source_reached() ? "the planner says the source is reached"
                               : "the planner ended it (the step limit, or the policy is done)";
}

int Survey(const ChannelPtr& channel, const SurveyFlags& f) {
  absl::StatusOr<AreaAndStart> where =
      LoadAreaAndStart(f.plan.layout, f.plan.start, ShippedLayoutDir());
  if (!where.ok()) return Fail(where.status());
  const Area& area = where->area;
  const Cell start = where->start;
  PlannerClient client(channel);
  const bool ask = isatty(STDIN_FILENO);
  LineDetector detector(std::cin, start, f.dwell, [ask](Cell c) {
    if (!ask) return;
    std::fprintf(stderr, "counts at (%d, %d): ", c.x, c.y);
    std::fflush(stderr);
  });
  RemoteSearchOptions options = PlanOptions(f.plan);
  std::unique_ptr<SurveyLog> log;
  if (!f.log.empty()) {
    absl::StatusOr<std::unique_ptr<SurveyLog>> opened =
        SurveyLog::Open(f.log, SurveyLogHeader(SettingsOf(f.plan, area, start)));
    if (!opened.ok()) return Fail(opened.status());
    log = *std::move(opened);
    if (log->logged() > 0) {
      std::fprintf(stderr, "replaying the %d measurements of %s, then reading on from the input\n",
                   log->logged(), f.log.c_str());
    }
    detector.ReplayFirst(log->replay(), f.log);
    detector.RecordWith([&log](const Measurement& m) { return log->Append(m); });
    // The version the survey began on, whatever has been published since.
    if (const std::optional<PinnedModel>& pinned = log->pinned()) {
      options.model = pinned->model;
      options.model_version = pinned->version;
      std::fprintf(stderr, "%s pins model %s version %d, the one the survey began on\n",
                   f.log.c_str(), pinned->model.c_str(), pinned->version);
    }
    detector.OnStarted([&log](const v1::StartSearchResponse& started) {
      return log->Pin(started.model(), started.model_version());
    });
  }
  auto on_step = [&f](const std::vector<Measurement>& path, const v1::Guidance& g) {
    if (f.plan.json) return;
    const std::optional<Move> move = server::MoveFromProto(g.next_move());
    std::string next = "the search ends";
    if (!g.search_ended() && move) {
      const Cell to = Neighbor(path.back().position, *move);
      next = absl::StrFormat("go %s to (%d, %d)", MoveName(*move), to.x, to.y);
    }
    std::printf("%s -> %s\n", StepLine(path.back(), g).c_str(), next.c_str());
    std::fflush(stdout);
  };
  absl::StatusOr<DetectorSearch> r =
      RunDetectorSearch(client, area, start, detector, options, on_step);
  if (!r.ok()) return Fail(r.status());
  const int moves = static_cast<int>(r->path.size()) - 1;
  if (f.plan.json) {
    PrintJson({{"policy", r->started.policy()},
               {"model", r->started.model()},
               {"model_version", r->started.model_version()},
               {"steps", moves},
               {"path", PathToJson(r->path)},
               {"search_ended", r->last.search_ended()},
               {"source_reached", r->last.source_reached()},
               {"estimate", EstimateToJson(r->estimate)},
               {"background_cps", r->last.background_cps()},
               {"session_id", r->started.session_id()},
               {"resumed_sessions", r->resumed}});
    return 0;
  }
  std::printf("survey ended after %d moves with policy %s%s: %s.\n", moves,
              r->started.policy().c_str(), ModelNote(r->started).c_str(), SurveyEnd(r->last));
  PrintResumed(r->resumed);
  if (f.plan.background_uncertainty > 0.0) {
    std::printf("background learned from the counts: %.1f cps (told %.1f cps)\n",
                r->last.background_cps(), f.plan.background);
  }
  PrintFinalEstimate(r->estimate);
  return 0;
}

// --- estimate -----------------------------------------------------------------------------

}  // namespace

Command AddSurveyCommand(CLI::App& tool) {
  auto f = std::make_shared<SurveyFlags>();
  CLI::App* survey = tool.add_subcommand(
      "survey",
      "search with a real detector: reads one measurement per line from standard input and "
      "prints the planner's next move after each, until it says the source is reached or the "
      "input ends");
  AddPlanOptions(survey, f->plan, "seeds the policy's own random choices");
  survey->add_option("--dwell", f->dwell, "seconds of a measurement whose line gives no DWELL")
      ->capture_default_str()
      ->check(Positive());
  survey
      ->add_option("--log", f->log,
                   "keep each measurement the planner has answered in FILE, synced to disk; a "
                   "survey started again with the same FILE and settings replays them first and "
                   "goes on where it stopped")
      ->option_text("FILE");
  survey->add_flag("--json", f->plan.json,
                   "print the survey as JSON at its end (path, estimate, how it ended)");
  survey->footer(
      "Input, one measurement per line: COUNTS [DWELL], taken where the planner said to go (the "
      "start node first), or X,Y COUNTS [DWELL], taken at node X,Y instead (a move that failed: "
      "the node the detector stayed on). Blank lines and lines starting with # are skipped; the "
      "end of the input ends the survey. On a terminal each line is asked for. Example: printf "
      "'25\\n27\\n' | radsearch survey --layout one-wall --policy bayes\n\n"
      "With --log FILE a survey whose client died goes on: run the same command again and type "
      "the next line. FILE starts with the settings the survey was started with and refuses "
      "others. It also keeps the model version the planner chose, and the survey goes on with "
      "that version, whatever has been published since (it fails where that version is gone).\n\n" +
      std::string(kTlsFooter));

  return {survey, [f](const server::ClientCredentials& tls) {
            return RunOn(f->plan.server, tls, [&](const ChannelPtr& c) { return Survey(c, *f); });
          }};
}

}  // namespace radsearch::client
