// radsearch policies: the navigators the planner serves.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/cli/cli_common.h"
#include "client/cli/command.h"
#include "common/command_line.h"

namespace radsearch::client {
namespace {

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

}  // namespace

struct PoliciesFlags {
  std::string server = kPlannerAddress;
  bool json = false;
};

Command AddPoliciesCommand(CLI::App& tool) {
  auto f = std::make_shared<PoliciesFlags>();
  CLI::App* policies = tool.add_subcommand("policies", "list the navigators the planner serves");
  AddServerOption(policies, f->server, "planner address", "RADSEARCH_PLANNER");
  policies->add_flag("--json", f->json, "JSON output");
  policies->footer(kTlsFooter);
  return {policies, [f](const server::ClientCredentials& tls) {
            return RunOn(f->server, tls, [&](const ChannelPtr& c) { return Policies(c, f->json); });
          }};
}

}  // namespace radsearch::client
