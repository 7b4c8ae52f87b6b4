// radsearch: the command-line client of the planner and trainer servers.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/line_detector.h"
#include "client/load_generator.h"
#include "client/planner_client.h"
#include "client/survey_log.h"
#include "client/trainer_client.h"
#include "common/command_line.h"
#include "models/estimate/running_estimator.h"
#include "models/estimate/source_plane.h"
#include "models/eval/search_json.h"
#include "models/eval/text_map.h"
#include "models/policy/policy_registry.h"
#include "server/common/grpc_server.h"
#include "server/common/proto_convert.h"
#include "server/common/tls.h"

namespace radsearch::client {
namespace {

constexpr char kTool[] = "radsearch";
constexpr char kTlsFooter[] =
    "TLS: --tls, --tls-ca FILE, --tls-cert FILE, --tls-key FILE, --tls-server-name NAME (see "
    "radsearch --help; RADSEARCH_TLS, RADSEARCH_TLS_CA, ... set them too); without them the call "
    "is plaintext.";

using ChannelPtr = std::shared_ptr<grpc::Channel>;

// One line: the message and its code, and what to check for a server that cannot be
// reached (the gRPC message names the address tried, and a failed TLS handshake) or that
// does not serve the call (the other of the two servers: gRPC gives no message then).
int Fail(const absl::Status& status) {
  std::string message(status.message());
  const char* hint = "";
  if (absl::IsUnavailable(status)) {
    hint =
        ": is a server running at the --server address, and does it serve TLS exactly when "
        "--tls or --tls-ca is given?";
  } else if (absl::IsUnimplemented(status)) {
    hint =
        ": search, survey, policies, models and bench call the planner, finetune and jobs the "
        "trainer";
    if (message.empty()) message = "the server at the --server address does not serve this call";
  }
  std::fprintf(stderr, "%s: %s (%s%s)\n", kTool, message.c_str(),
               absl::StatusCodeToString(status.code()).c_str(), hint);
  return 1;
}

void PrintJson(const nlohmann::json& j) { std::printf("%s\n", j.dump(2).c_str()); }

nlohmann::json JobJson(const v1::Job& j) {
  nlohmann::json out = {{"job_id", j.job_id()},
                        {"state", server::JobStateName(j.state())},
                        {"base_model", j.request().base_model()},
                        {"base_version", j.request().base_version()},
                        {"layouts", j.request().layouts_size()},
                        {"episodes_done", j.episodes_done()},
                        {"episodes_total", j.episodes_total()},
                        {"elapsed_seconds", j.elapsed_seconds()},
                        {"eta_seconds", j.eta_seconds()},
                        {"mean_reward", j.mean_reward()},
                        {"message", j.message()},
                        {"created", j.created()}};
  if (!j.result_model().empty()) {
    out["result_model"] = j.result_model();
    out["result_version"] = j.result_version();
  }
  if (!j.evaluation_json().empty()) out["evaluation"] = nlohmann::json::parse(j.evaluation_json());
  return out;
}

nlohmann::json ModelJson(const v1::ModelInfo& m, bool full) {
  nlohmann::json out = {{"name", m.name()},
                        {"version", m.version()},
                        {"created", m.created()},
                        {"default", m.is_default()},
                        {"max_area", absl::StrFormat("%dx%d", m.input_width(), m.input_height())},
                        {"layout_hashes", m.layout_hashes()}};
  if (!m.base_model().empty())
    out["base"] = {{"name", m.base_model()}, {"version", m.base_version()}};
  if (full && !m.metadata_json().empty())
    out["metadata"] = nlohmann::json::parse(m.metadata_json());
  return out;
}

std::string Bar(double fraction, int width) {
  const int n = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * width));
  return "[" + std::string(static_cast<size_t>(n), '#') +
         std::string(static_cast<size_t>(width - n), '.') + "]";
}

void PrintJobLine(const v1::Job& j, bool tty) {
  const double f = j.episodes_total() > 0 ? static_cast<double>(j.episodes_done()) /
                                                static_cast<double>(j.episodes_total())
                                          : 0.0;
  std::fprintf(stderr, "%s%s %-9s %s %lld/%lld episodes, reward %.2f, %.0f s, ETA %.0f s%s",
               tty ? "\r\033[K" : "", j.job_id().c_str(), server::JobStateName(j.state()).c_str(),
               Bar(f, 30).c_str(), static_cast<long long>(j.episodes_done()),
               static_cast<long long>(j.episodes_total()), j.mean_reward(), j.elapsed_seconds(),
               j.eta_seconds(), tty ? "" : "\n");
  std::fflush(stderr);
}

// --- search -----------------------------------------------------------------------------

// --server of a command: the address (its default shown in --help), from `env` where the
// command line does not give it.
void AddServerOption(CLI::App* command, std::string& address, const char* what, const char* env) {
  command->add_option("--server", address, what)->capture_default_str()->envname(env);
}

// What search and survey ask the planner for.
struct PlanFlags {
  std::string server = "127.0.0.1:50051";
  std::string layout = "empty";
  std::string start = "0,0";
  std::string policy;
  std::string model;
  int model_version = 0;
  double background = 25.0;
  double background_uncertainty = 0.0;  // bayes, dqn: log b's standard deviation; 0 = known.
  int max_steps = 100;
  std::uint64_t seed = 1;
  std::vector<double> intensity_range;  // bayes: MIN, MAX cps; empty = its default.
  double resume_seconds = RemoteSearchOptions{}.resume_seconds;
  bool json = false;
};

// The options of PlanFlags; `seed_help` says what --seed seeds.
void AddPlanOptions(CLI::App* command, PlanFlags& f, const std::string& seed_help) {
  AddServerOption(command, f.server, "planner address", "RADSEARCH_PLANNER");
  command->add_option("--layout", f.layout, LayoutHelp("the area to search"))
      ->capture_default_str();
  command->add_option("--start", f.start, "start node X,Y")->capture_default_str();
  command->add_option("--policy", f.policy,
                      "navigator (radsearch policies); default: the planner's");
  command->add_option("--model", f.model, "model for dqn; default: chosen by the planner");
  command->add_option("--model-version", f.model_version, "model version; 0 = newest")
      ->check(NonNegative())
      ->capture_default_str();
  command->add_option("--background", f.background, "background rate, cps")
      ->capture_default_str()
      ->check(Positive());
  command
      ->add_option("--background-uncertainty", f.background_uncertainty,
                   "bayes, and dqn with a source-plane model (the shipped one): how well "
                   "--background is known, as the standard deviation of log b (0.2: to within "
                   "about 20 %); the policy learns the background from the counts. A background "
                   "stated too low otherwise rules out the ground that walls hide (default 0: "
                   "known exactly)")
      ->check(CLI::Range(0.0, 1.0));
  command->add_option("--max-steps", f.max_steps, "moves at most")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  AddSeedOption(*command, &f.seed, seed_help)->capture_default_str();
  command
      ->add_option("--intensity-range", f.intensity_range,
                   "bayes only: MIN,MAX cps the source's intensity is known to lie in; the "
                   "policy plans with it and the planner's estimates keep to it (default: the "
                   "policy's, 10,100000)")
      ->delimiter(',')
      ->expected(2)
      ->check(Positive());
  command
      ->add_option("--resume-seconds", f.resume_seconds,
                   "when the planner loses the session (a restart) or cannot be reached, keep "
                   "trying this long to go on in a new session that replays the measurements; 0: "
                   "give up at once")
      ->capture_default_str()
      ->check(NonNegative());
}

RemoteSearchOptions PlanOptions(const PlanFlags& f) {
  RemoteSearchOptions o;
  o.policy = f.policy;
  o.model = f.model;
  o.model_version = f.model_version;
  o.env.background_cps = f.background;
  o.background_uncertainty = f.background_uncertainty;
  o.env.max_steps = f.max_steps;
  o.policy_seed = f.seed;
  o.resume_seconds = f.resume_seconds;
  if (f.intensity_range.size() == 2) {
    o.min_intensity_cps = f.intensity_range[0];
    o.max_intensity_cps = f.intensity_range[1];
  }
  return o;
}

// "move 3 at (1, 2): 31 counts; estimate (...) +- (...) m, 900 cps; P(source within 0.75 m)
// 0.12": the latest measurement and the planner's answer to it.
std::string StepLine(const Measurement& m, const v1::Guidance& g) {
  std::string line = absl::StrFormat("move %d at (%d, %d): %.0f counts", g.steps(), m.position.x,
                                     m.position.y, m.counts);
  if (g.estimate().has_signal()) {
    absl::StrAppendFormat(
        &line, "; estimate (%.2f, %.2f) +- (%.2f, %.2f) m, %.0f cps; P(source within %.2f m) %.2f",
        g.estimate().x(), g.estimate().y(), g.estimate().sigma_x(), g.estimate().sigma_y(),
        g.estimate().intensity(), RunningEstimatorOptions{}.reach_radius, g.source_probability());
  }
  return line;
}

// " (model dqn-10x10/2)", or "" for a policy without a model.
std::string ModelNote(const v1::StartSearchResponse& started) {
  return started.model().empty()
             ? ""
             : absl::StrFormat(" (model %s/%d)", started.model(), started.model_version());
}

void PrintResumed(int resumed) {
  if (resumed > 0) {
    std::printf(
        "the planner lost the session %d time(s); the search went on each time in a new session "
        "that replayed its measurements\n",
        resumed);
  }
}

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

// --- survey -----------------------------------------------------------------------------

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

// The last line of a survey or an estimate.
void PrintFinalEstimate(const std::optional<SourceEstimate>& estimate) {
  if (estimate && estimate->has_signal) {
    const SourceEstimate& e = *estimate;
    std::printf("final estimate: (%.2f, %.2f) +- (%.2f, %.2f) m, %.0f +- %.0f cps\n", e.position.x,
                e.position.y, e.sigma_x, e.sigma_y, e.intensity_cps, e.sigma_intensity);
  } else {
    std::printf("final estimate: none, the measurements hold no source signal\n");
  }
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

struct EstimateFlags {
  std::string input = "-";
  std::string layout = "empty";
  double background = 25.0;
  double background_uncertainty = 0.0;
  std::vector<double> intensity_range;
  double dwell = 1.0;
  bool json = false;
};

// The background a session told `background_cps` to within `uncertainty` learns from `walk`,
// as the planner gives it to its estimates (Policy::LearnedBackground): from the source
// plane's posterior where a model ran the survey (dqn; `ran_model`), else from bayes's.
absl::StatusOr<double> LearnedBackground(const Area& area, const SearchState& walk,
                                         double background_cps, double uncertainty,
                                         const std::vector<double>& range, bool ran_model) {
  if (ran_model) {  // The plane's posterior does not depend on the network's weights.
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
  if (uncertainty > 0.0) {
    absl::StatusOr<double> learned = LearnedBackground(*area, record->walk, told, uncertainty,
                                                       range, record->pinned.has_value());
    if (!learned.ok()) return Fail(learned.status());
    o.background_cps = *learned;
  }
  const RunningEstimate running = EstimateRunning(CandidateGrid(*area), record->walk, o);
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

// --- the others ---------------------------------------------------------------------------

int Policies(const ChannelPtr& channel, bool json) {
  PlannerClient client(channel);
  absl::StatusOr<v1::ListPoliciesResponse> r = client.ListPolicies();
  if (!r.ok()) return Fail(r.status());
  nlohmann::json j = nlohmann::json::array();
  for (const v1::PolicyInfo& p : r->policies()) {
    if (json) {
      j.push_back({{"name", p.name()},
                   {"description", p.description()},
                   {"uses_model", p.uses_model()},
                   {"takes_intensity_range", p.takes_intensity_range()},
                   {"learns_background", p.learns_background()}});
    } else {
      std::printf("%-10s %s%s%s%s\n", p.name().c_str(), p.description().c_str(),
                  p.uses_model() ? " [model]" : "",
                  p.takes_intensity_range() ? " [--intensity-range]" : "",
                  p.learns_background() ? " [--background-uncertainty]" : "");
    }
  }
  if (json) PrintJson(j);
  return 0;
}

int ModelsList(const ChannelPtr& channel, bool json) {
  PlannerClient client(channel);
  absl::StatusOr<v1::ListModelsResponse> r = client.ListModels();
  if (!r.ok()) return Fail(r.status());
  nlohmann::json j = nlohmann::json::array();
  if (!json && r->models().empty()) {
    std::printf("the planner's model store holds no models\n");
  } else if (!json) {
    std::printf("%-20s %7s  %-20s %-7s %-8s %s\n", "MODEL", "VERSION", "CREATED", "DEFAULT",
                "MAX AREA", "BASE / LAYOUTS");
  }
  for (const v1::ModelInfo& m : r->models()) {
    if (json) {
      j.push_back(ModelJson(m, false));
      continue;
    }
    std::string base =
        m.base_model().empty() ? "-" : absl::StrFormat("%s/%d", m.base_model(), m.base_version());
    for (const std::string& h : m.layout_hashes()) base += " " + h;
    std::printf("%-20s %7d  %-20s %-7s %-8s %s\n", m.name().c_str(), m.version(),
                m.created().c_str(), m.is_default() ? "yes" : "",
                absl::StrFormat("%dx%d", m.input_width(), m.input_height()).c_str(), base.c_str());
  }
  if (json) PrintJson(j);
  return 0;
}

int ModelsShow(const ChannelPtr& channel, const std::string& name, int version) {
  PlannerClient client(channel);
  absl::StatusOr<v1::ModelInfo> m = client.GetModel(name, version);
  if (!m.ok()) return Fail(m.status());
  PrintJson(ModelJson(*m, true));
  return 0;
}

int Health(const ChannelPtr& channel, const std::string& server, const std::string& service) {
  PlannerClient client(channel, 3.0);
  absl::StatusOr<std::string> s = client.Health(service);
  if (!s.ok()) return Fail(s.status());
  std::printf("%s %s\n", server.c_str(), s->c_str());
  return *s == "SERVING" ? 0 : 3;
}

struct FineTuneFlags {
  std::string server = "127.0.0.1:50052";
  std::vector<std::string> layouts;
  std::int64_t episodes = 0;
  std::uint64_t seed = 0;
  std::string base;
  int base_version = 0;
  std::string output_model;
  bool wait = false;
  bool json = false;
  std::string tls_args;  // The TLS options given, for the follow-up command it suggests.
};

int WatchJob(TrainerClient& client, const std::string& id, bool json) {
  const bool tty = isatty(STDERR_FILENO);
  absl::StatusOr<v1::Job> last = client.Watch(id, [&](const v1::Job& j) { PrintJobLine(j, tty); });
  if (tty) std::fprintf(stderr, "\n");
  if (!last.ok()) return Fail(last.status());
  if (json) {
    PrintJson(JobJson(*last));
  } else {
    std::printf("%s %s: %s\n", last->job_id().c_str(), server::JobStateName(last->state()).c_str(),
                last->message().c_str());
    if (!last->evaluation_json().empty()) {
      std::printf("evaluation (base vs tuned):\n%s\n",
                  nlohmann::json::parse(last->evaluation_json()).dump(2).c_str());
    }
  }
  return last->state() == v1::JOB_STATE_SUCCEEDED ? 0 : 1;
}

int FineTune(const ChannelPtr& channel, const FineTuneFlags& f) {
  v1::FineTuneRequest request;
  for (const std::string& l : f.layouts) {
    absl::StatusOr<Area> area = LoadLayout(l, ShippedLayoutDir());
    if (!area.ok()) return Fail(area.status());
    *request.add_layouts() = server::AreaToProto(*area);
  }
  request.set_episodes(f.episodes);
  request.set_seed(f.seed);
  request.set_base_model(f.base);
  request.set_base_version(f.base_version);
  request.set_output_model(f.output_model);
  TrainerClient client(channel);
  absl::StatusOr<v1::Job> job = client.Submit(request);
  if (!job.ok()) return Fail(job.status());
  if (!f.wait) {
    if (f.json) {
      PrintJson(JobJson(*job));
    } else {
      std::printf(
          "%s queued (%lld episodes); follow it with: radsearch jobs watch %s --server %s%s\n",
          job->job_id().c_str(), static_cast<long long>(job->episodes_total()),
          job->job_id().c_str(), f.server.c_str(), f.tls_args.c_str());
    }
    return 0;
  }
  return WatchJob(client, job->job_id(), f.json);
}

int Jobs(const ChannelPtr& channel, const std::string& action, const std::string& id, bool json) {
  TrainerClient client(channel);
  if (action == "list") {
    absl::StatusOr<v1::ListJobsResponse> r = client.List();
    if (!r.ok()) return Fail(r.status());
    nlohmann::json j = nlohmann::json::array();
    for (const v1::Job& job : r->jobs()) {
      if (json) {
        j.push_back(JobJson(job));
      } else {
        std::printf("%s %-9s %lld/%lld episodes  %s\n", job.job_id().c_str(),
                    server::JobStateName(job.state()).c_str(),
                    static_cast<long long>(job.episodes_done()),
                    static_cast<long long>(job.episodes_total()), job.message().c_str());
      }
    }
    if (json) PrintJson(j);
    if (!json && r->jobs().empty()) std::printf("the trainer has no jobs\n");
    return 0;
  }
  if (action == "watch") return WatchJob(client, id, json);
  absl::StatusOr<v1::Job> job = action == "cancel" ? client.Cancel(id) : client.Get(id);
  if (!job.ok()) return Fail(job.status());
  PrintJson(JobJson(*job));
  return 0;
}

struct BenchFlags {
  std::string server = "127.0.0.1:50051";
  int sessions = 64;
  double seconds = 10.0;
  std::string layout = "empty";
  double intensity = 1000.0;
  std::string policy;
  std::uint64_t seed = 1;
  bool json = false;
};

int Bench(const ChannelPtr& channel, const BenchFlags& f) {
  absl::StatusOr<Area> area = LoadLayout(f.layout, ShippedLayoutDir());
  if (!area.ok()) return Fail(area.status());
  LoadOptions o;
  o.sessions = f.sessions;
  o.seconds = f.seconds;
  o.area = *area;
  o.intensity_cps = f.intensity;
  o.policy = f.policy;
  o.seed = f.seed;
  if (!f.json) {
    std::fprintf(stderr, "%d sessions searching %s at %.0f cps through %s for %.0f s...\n",
                 f.sessions, f.layout.c_str(), f.intensity, f.server.c_str(), f.seconds);
  }
  absl::StatusOr<LoadReport> r = RunLoad(channel, o);
  if (!r.ok()) return Fail(r.status());
  if (f.json) {
    PrintJson({{"sessions", f.sessions},
               {"seconds", r->seconds},
               {"observations", r->observations},
               {"observations_per_second", r->observations_per_second},
               {"searches", r->searches},
               {"errors", r->errors},
               {"observe_latency_us",
                {{"p50", r->p50_us}, {"p90", r->p90_us}, {"p99", r->p99_us}, {"max", r->max_us}}}});
  } else {
    std::printf("%lld observations in %.1f s: %.0f observations/s, %lld searches, %lld errors\n",
                static_cast<long long>(r->observations), r->seconds, r->observations_per_second,
                static_cast<long long>(r->searches), static_cast<long long>(r->errors));
    std::printf("Observe latency: p50 %.0f us, p90 %.0f us, p99 %.0f us, max %.0f us\n", r->p50_us,
                r->p90_us, r->p99_us, r->max_us);
    if (!r->first_error.empty()) std::printf("first error: %s\n", r->first_error.c_str());
  }
  return r->errors == 0 ? 0 : 1;
}

int Main(int argc, char** argv) {
  // A failed call's message already holds what gRPC says (a refused TLS handshake, say).
  server::SilenceGrpcLogs();
  CLI::App app{
      "radsearch: the client of the radsearch planner (search, survey, policies, models, health, "
      "bench) and trainer (finetune, jobs) servers; estimate runs here, with no server.\n"
      "Planner commands take --server host:port (default 127.0.0.1:50051), trainer commands "
      "--server of the trainer (default 127.0.0.1:50052); RADSEARCH_PLANNER and RADSEARCH_TRAINER "
      "set them for every command. Calls are plaintext unless a --tls option is given (before "
      "or after the command, or in its RADSEARCH_TLS* variable)."};
  app.require_subcommand(1);
  AddVersionFlag(app, kTool);
  // The TLS options belong to the whole tool; the commands pass them up.
  app.fallthrough();
  server::ClientTls tls;
  app.add_flag("--tls", tls.tls,
               "call the server over TLS, verifying it against the system's root certificates")
      ->envname("RADSEARCH_TLS");
  app.add_option("--tls-ca", tls.ca_file,
                 "call over TLS, verifying the server against these PEM roots (a private CA)")
      ->envname("RADSEARCH_TLS_CA");
  CLI::Option* cert =
      app.add_option(
             "--tls-cert", tls.cert_file,
             "PEM client certificate, for a server that requires one (mutual TLS; with --tls-key)")
          ->envname("RADSEARCH_TLS_CERT");
  CLI::Option* key = app.add_option("--tls-key", tls.key_file, "PEM private key of --tls-cert")
                         ->envname("RADSEARCH_TLS_KEY");
  cert->needs(key);
  key->needs(cert);
  app.add_option("--tls-server-name", tls.server_name,
                 "name to verify in the server's certificate, where --server does not hold it")
      ->envname("RADSEARCH_TLS_SERVER_NAME");

  SearchFlags sf;
  CLI::App* search = app.add_subcommand(
      "search",
      "play a simulated detector against the planner and draw the search live: the planner "
      "chooses every move and says when its estimate puts the source at the detector");
  AddPlanOptions(search, sf.plan, "seeds the simulated counts and the policy");
  search->add_option("--source", sf.source, "true source position X,Y in metres (the simulator's)")
      ->required();
  search->add_option("--intensity", sf.intensity, "source intensity, cps at 1 m")
      ->capture_default_str()
      ->check(NonNegative());
  search
      ->add_option("--delay", sf.delay, "seconds between drawn steps (default 0.15 on a terminal)")
      ->check(NonNegative());
  search->add_flag("--json", sf.plan.json,
                   "print the search as JSON (as radsearch-lab simulate --json)");

  SurveyFlags vf;
  CLI::App* survey = app.add_subcommand(
      "survey",
      "search with a real detector: reads one measurement per line from standard input and "
      "prints the planner's next move after each, until it says the source is reached or the "
      "input ends");
  AddPlanOptions(survey, vf.plan, "seeds the policy's own random choices");
  survey->add_option("--dwell", vf.dwell, "seconds of a measurement whose line gives no DWELL")
      ->capture_default_str()
      ->check(Positive());
  survey
      ->add_option("--log", vf.log,
                   "keep each measurement the planner has answered in FILE, synced to disk; a "
                   "survey started again with the same FILE and settings replays them first and "
                   "goes on where it stopped")
      ->option_text("FILE");
  survey->add_flag("--json", vf.plan.json,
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

  EstimateFlags ef;
  CLI::App* estimate = app.add_subcommand(
      "estimate",
      "estimate the source from a survey's measurements, here and without a planner: the fit "
      "the planner ends a survey with, e.g. from a survey's --log once it is over");
  estimate
      ->add_option("file", ef.input,
                   "a survey's --log FILE, or lines of X,Y COUNTS [DWELL] in the walk's order; - "
                   "or none: standard input")
      ->capture_default_str();
  estimate->add_option("--layout", ef.layout, LayoutHelp("the area surveyed"))
      ->capture_default_str();
  CLI::Option* estimate_background =
      estimate->add_option("--background", ef.background, "background rate, cps")
          ->default_str("the log's, else 25")
          ->check(Positive());
  CLI::Option* estimate_range =
      estimate
          ->add_option("--intensity-range", ef.intensity_range,
                       "MIN,MAX cps the source's intensity is known to lie in; default: the "
                       "log's, else none")
          ->delimiter(',')
          ->expected(2)
          ->check(Positive());
  CLI::Option* estimate_uncertainty =
      estimate
          ->add_option("--background-uncertainty", ef.background_uncertainty,
                       "how well the background is known, as for survey: above 0 it is learned "
                       "from the counts, as the survey's session learned it")
          ->default_str("the log's, else 0")
          ->check(CLI::Range(0.0, 1.0));
  estimate->add_option("--dwell", ef.dwell, "seconds of a measurement whose line gives no DWELL")
      ->capture_default_str()
      ->check(Positive());
  estimate->add_flag("--json", ef.json, "print the estimate as JSON");
  estimate->footer(
      "A log's first line names the area and the settings of its survey: another area is "
      "refused, and its background, background uncertainty and intensity range are used unless "
      "given here. A last line "
      "that a crash cut short is dropped, as a survey started again with the log drops it. "
      "Example: radsearch estimate --layout one-wall walk.log");

  std::string server_planner = "127.0.0.1:50051";
  std::string server_trainer = "127.0.0.1:50052";
  bool json = false;
  CLI::App* policies = app.add_subcommand("policies", "list the navigators the planner serves");
  AddServerOption(policies, server_planner, "planner address", "RADSEARCH_PLANNER");
  policies->add_flag("--json", json, "JSON output");

  // `models` and `jobs` own --server and --json: their actions pass them up (the tool's
  // fallthrough), so they go before or after the action.
  auto group_options = [&json](CLI::App* group, std::string& server, const char* what,
                               const char* env, const char* json_what) {
    AddServerOption(group, server, what, env);
    group->add_flag("--json", json, json_what);
    const std::string name = absl::StrCat("radsearch ", group->get_name());
    for (CLI::App* action : group->get_subcommands({})) {
      action->footer(absl::StrCat("--server HOST:PORT (or ", env, ") and --json: options of ", name,
                                  " (", name, " --help), before or after the action.\n",
                                  kTlsFooter));
    }
  };
  CLI::App* models = app.add_subcommand("models", "the planner's models: list | show NAME");
  models->require_subcommand(1);
  CLI::App* models_list = models->add_subcommand("list", "every loaded model version");
  std::string model_name;
  int model_version = 0;
  CLI::App* models_show =
      models->add_subcommand("show", "one model version with its metadata (JSON)");
  models_show->add_option("name", model_name, "model name (default: the default model)");
  models_show->add_option("--version", model_version, "version; 0 = newest")
      ->capture_default_str()
      ->check(NonNegative());
  group_options(models, server_planner, "planner address", "RADSEARCH_PLANNER",
                "JSON output of list (show always prints JSON)");

  std::string health_service;
  CLI::App* health =
      app.add_subcommand("health", "grpc.health.v1 status of a server (exit 0 when SERVING)");
  AddServerOption(health, server_planner, "server address", "RADSEARCH_PLANNER");
  health->add_option("--service", health_service, "service name; default: the whole server");

  FineTuneFlags ff;
  CLI::App* finetune =
      app.add_subcommand("finetune",
                         "submit wall layouts to the trainer: it fine-tunes a model on them and "
                         "publishes a new version the planner then uses for those layouts");
  AddServerOption(finetune, ff.server, "trainer address", "RADSEARCH_TRAINER");
  finetune
      ->add_option("--layout", ff.layouts,
                   LayoutHelp("a wall layout to fine-tune on (repeat for several)"))
      ->required();
  finetune->add_option("--episodes", ff.episodes, "training episodes; 0 = the trainer's 6000")
      ->capture_default_str()
      ->check(NonNegative());
  AddSeedOption(*finetune, &ff.seed, "training seed; 0 = the recipe's")->capture_default_str();
  finetune->add_option("--base", ff.base, "base model; default: the trainer's default");
  finetune->add_option("--base-version", ff.base_version, "base version; 0 = newest")
      ->capture_default_str()
      ->check(NonNegative());
  finetune->add_option("--output-model", ff.output_model,
                       "name to publish under; default: the base's");
  finetune->add_flag("--wait", ff.wait, "follow the job with a progress bar until it ends");
  finetune->add_flag("--json", ff.json, "JSON output");

  std::string job_id;
  CLI::App* jobs =
      app.add_subcommand("jobs", "the trainer's jobs: list | show ID | watch ID | cancel ID");
  jobs->require_subcommand(1);
  std::string jobs_action;
  for (const char* action : {"list", "show", "watch", "cancel"}) {
    CLI::App* sub = jobs->add_subcommand(
        action, std::string(action) + (std::string(action) == "list" ? " every job" : " one job"));
    if (std::string(action) != "list") sub->add_option("job_id", job_id, "job id")->required();
    sub->callback([&jobs_action, action] { jobs_action = action; });
  }
  group_options(jobs, server_trainer, "trainer address", "RADSEARCH_TRAINER", "JSON output");

  BenchFlags bf;
  CLI::App* bench = app.add_subcommand("bench",
                                       "load generator: concurrent simulated searches; prints "
                                       "Observe latency percentiles and observations per second");
  AddServerOption(bench, bf.server, "planner address", "RADSEARCH_PLANNER");
  bench->add_option("--sessions", bf.sessions, "concurrent searches")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  bench->add_option("--seconds", bf.seconds, "measuring time")
      ->capture_default_str()
      ->check(Positive());
  bench->add_option("--layout", bf.layout, LayoutHelp("the area of every search"))
      ->capture_default_str();
  bench->add_option("--intensity", bf.intensity, "source intensity, cps")
      ->capture_default_str()
      ->check(NonNegative());
  bench->add_option("--policy", bf.policy, "navigator; default: the planner's");
  AddSeedOption(*bench, &bf.seed, "seeds the searches")->capture_default_str();
  bench->add_flag("--json", bf.json, "JSON output");

  for (CLI::App* command : {search, policies, health, finetune, bench}) command->footer(kTlsFooter);
  if (std::optional<int> code = ParseCommandLine(app, argc, argv, kTool)) return *code;
  ff.tls_args = absl::StrCat(tls.tls ? " --tls" : "", tls.ca_file.empty() ? "" : " --tls-ca ",
                             tls.ca_file, tls.cert_file.empty() ? "" : " --tls-cert ",
                             tls.cert_file, tls.key_file.empty() ? "" : " --tls-key ", tls.key_file,
                             tls.server_name.empty() ? "" : " --tls-server-name ", tls.server_name);
  // Runs `command` on a channel to `address` with the TLS options.
  auto on = [&tls](const std::string& address, auto command) {
    absl::StatusOr<ChannelPtr> channel = server::MakeTlsChannel(address, tls);
    return channel.ok() ? command(*channel) : Fail(channel.status());
  };
  if (search->parsed())
    return on(sf.plan.server, [&](const ChannelPtr& c) { return Search(c, sf); });
  if (survey->parsed())
    return on(vf.plan.server, [&](const ChannelPtr& c) { return Survey(c, vf); });
  if (estimate->parsed()) {
    return Estimate(ef, estimate_background->count() > 0, estimate_uncertainty->count() > 0,
                    estimate_range->count() > 0);
  }
  if (policies->parsed())
    return on(server_planner, [&](const ChannelPtr& c) { return Policies(c, json); });
  if (models_list->parsed())
    return on(server_planner, [&](const ChannelPtr& c) { return ModelsList(c, json); });
  if (models_show->parsed()) {
    return on(server_planner,
              [&](const ChannelPtr& c) { return ModelsShow(c, model_name, model_version); });
  }
  if (health->parsed()) {
    return on(server_planner,
              [&](const ChannelPtr& c) { return Health(c, server_planner, health_service); });
  }
  if (finetune->parsed())
    return on(ff.server, [&](const ChannelPtr& c) { return FineTune(c, ff); });
  if (jobs->parsed()) {
    return on(server_trainer,
              [&](const ChannelPtr& c) { return Jobs(c, jobs_action, job_id, json); });
  }
  if (bench->parsed()) return on(bf.server, [&](const ChannelPtr& c) { return Bench(c, bf); });
  return 2;
}

}  // namespace
}  // namespace radsearch::client

int main(int argc, char** argv) {
  radsearch::client::PollIdleConnectionsEvery(100);
  return radsearch::RunToolMain("radsearch", radsearch::client::Main, argc, argv);
}
