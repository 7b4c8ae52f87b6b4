// radsearch search: a simulated detector against the planner, drawn live.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/cli/cli_common.h"
#include "client/cli/command.h"
#include "common/command_line.h"
#include "models/estimate/running_estimator.h"
#include "models/eval/search_json.h"
#include "models/eval/text_map.h"
#include "server/common/proto_convert.h"

namespace radsearch::client {
namespace {

struct SearchFlags {
  PlanFlags plan;
  std::string source;
  double intensity = 1000.0;
  double delay = -1.0;
};

int Search(const ChannelPtr& channel, const SearchFlags& f) {
  const double reach = RunningEstimatorOptions{}.reach_radius;  // The planner's default.
  absl::StatusOr<AreaAndStart> where =
      LoadAreaAndStart(f.plan.layout, f.plan.start, ShippedLayoutDir());
  if (!where.ok()) return Fail(where.status());
  const Area& area = where->area;
  const Cell start = where->start;
  absl::StatusOr<Point> source = ParsePoint(f.source);
  if (!source.ok()) return Fail(source.status());
  EpisodeSpec spec{start, *source, f.intensity, f.plan.seed};
  if (absl::Status s = ValidateEpisode(area, spec); !s.ok()) return Fail(s);

  PlannerClient client(channel);
  const RemoteSearchOptions o = PlanOptions(f.plan);
  const bool draw = !f.plan.json && isatty(STDOUT_FILENO);
  const double delay = f.delay >= 0.0 ? f.delay : (draw ? 0.15 : 0.0);
  auto on_step = [&](const std::vector<Measurement>& path, const v1::Guidance& g) {
    if (f.plan.json) return;
    MapMarks marks;
    marks.path = path;
    marks.source = *source;
    if (g.estimate().has_signal()) marks.estimate = server::EstimateFromProto(g.estimate());
    if (draw) std::printf("\033[H\033[2J");
    if (draw || g.search_ended()) {
      std::printf("%s", DrawSearchMap(area, marks).c_str());
      std::printf("%s\n", StepLine(path.back(), g).c_str());
      std::fflush(stdout);
    }
    if (delay > 0.0 && !g.search_ended()) {
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    }
  };
  absl::StatusOr<RemoteSearch> r = RunRemoteSearch(client, area, spec, o, on_step);
  if (!r.ok()) return Fail(r.status());
  if (f.plan.json) {
    nlohmann::json j = SearchRecordToJson(r->record);
    j["model"] = r->started.model();
    j["model_version"] = r->started.model_version();
    j["source_reached"] = r->source_reached;
    j["final_distance_m"] = r->final_distance;
    j["session_id"] = r->started.session_id();
    j["resumed_sessions"] = r->resumed;
    PrintJson(j);
    return 0;
  }
  // The planner, not the simulated detector, ends the search: it may walk over the source's
  // node and on, and what counts is where it stopped.
  const bool on_node = r->record.path.back().position == NearestNode(*source);
  const std::string outcome =
      on_node                      ? "found the source's node"
      : r->final_distance <= reach ? "came within reach of the source (not on its node)"
      : r->record.found            ? "did NOT reach the source (it passed over the source's node)"
                                   : "did NOT reach the source";
  std::printf(
      "%s after %d moves (shortest path %d) with policy %s%s, ending %.2f m from the source; the "
      "planner %s.\n",
      outcome.c_str(), r->record.steps, r->record.oracle_steps, r->record.policy.c_str(),
      ModelNote(r->started).c_str(), r->final_distance,
      r->source_reached ? "says the source is reached" : "ended without declaring the source");
  PrintResumed(r->resumed);
  if (r->record.estimate && r->record.estimate->has_signal) {
    const SourceEstimate& e = *r->record.estimate;
    std::printf(
        "final estimate: (%.2f, %.2f) +- (%.2f, %.2f) m, %.0f +- %.0f cps (true: (%.2f, %.2f), "
        "%.0f cps)\n",
        e.position.x, e.position.y, e.sigma_x, e.sigma_y, e.intensity_cps, e.sigma_intensity,
        source->x, source->y, f.intensity);
  }
  return 0;
}

}  // namespace

Command AddSearchCommand(CLI::App& tool) {
  auto f = std::make_shared<SearchFlags>();
  CLI::App* search = tool.add_subcommand(
      "search",
      "play a simulated detector against the planner and draw the search live: the planner "
      "chooses every move and says when its estimate puts the source at the detector");
  AddPlanOptions(search, f->plan, "seeds the simulated counts and the policy");
  search->add_option("--source", f->source, "true source position X,Y in metres (the simulator's)")
      ->required();
  search->add_option("--intensity", f->intensity, "source intensity, cps at 1 m")
      ->capture_default_str()
      ->check(NonNegative());
  search
      ->add_option("--delay", f->delay, "seconds between drawn steps (default 0.15 on a terminal)")
      ->check(NonNegative());
  search->add_flag("--json", f->plan.json,
                   "print the search as JSON (as radsearch-lab simulate --json)");

  search->footer(kTlsFooter);
  return {search, [f](const server::ClientCredentials& tls) {
            return RunOn(f->plan.server, tls, [&](const ChannelPtr& c) { return Search(c, *f); });
          }};
}

}  // namespace radsearch::client
