#include "client/cli/cli_common.h"

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/command_line.h"
#include "models/estimate/running_estimator.h"

namespace radsearch::client {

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

int RunOn(const std::string& address, const server::ClientCredentials& tls,
          const std::function<int(const ChannelPtr&)>& command) {
  absl::StatusOr<ChannelPtr> channel = server::MakeClientChannel(address, tls);
  return channel.ok() ? command(*channel) : Fail(channel.status());
}

void AddGroupOptions(CLI::App* group, std::string& server, bool& json, const char* what,
                     const char* env, const char* json_what) {
  AddServerOption(group, server, what, env);
  group->add_flag("--json", json, json_what);
  const std::string name = absl::StrCat("radsearch ", group->get_name());
  for (CLI::App* action : group->get_subcommands({})) {
    action->footer(absl::StrCat("--server HOST:PORT (or ", env, ") and --json: options of ", name,
                                " (", name, " --help), before or after the action.\n", kTlsFooter));
  }
}

void AddServerOption(CLI::App* command, std::string& address, const char* what, const char* env) {
  command->add_option("--server", address, what)->capture_default_str()->envname(env);
}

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
                   "policy's, 10,1e8)")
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

void PrintFinalEstimate(const std::optional<SourceEstimate>& estimate) {
  if (estimate && estimate->has_signal) {
    const SourceEstimate& e = *estimate;
    std::printf("final estimate: (%.2f, %.2f) +- (%.2f, %.2f) m, %.0f +- %.0f cps\n", e.position.x,
                e.position.y, e.sigma_x, e.sigma_y, e.intensity_cps, e.sigma_intensity);
  } else {
    std::printf("final estimate: none, the measurements hold no source signal\n");
  }
}

}  // namespace radsearch::client
