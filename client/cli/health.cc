// radsearch health: a server's grpc.health.v1 status.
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

int Health(const ChannelPtr& channel, const std::string& server, const std::string& service) {
  PlannerClient client(channel, 3.0);
  absl::StatusOr<std::string> s = client.Health(service);
  if (!s.ok()) return Fail(s.status());
  std::printf("%s %s\n", server.c_str(), s->c_str());
  return *s == "SERVING" ? 0 : 3;
}

}  // namespace

struct HealthFlags {
  std::string server = kPlannerAddress;
  std::string service;  // Empty: the whole server.
};

Command AddHealthCommand(CLI::App& tool) {
  auto f = std::make_shared<HealthFlags>();
  CLI::App* health =
      tool.add_subcommand("health", "grpc.health.v1 status of a server (exit 0 when SERVING)");
  AddServerOption(health, f->server, "server address", "RADSEARCH_PLANNER");
  health->add_option("--service", f->service, "service name; default: the whole server");
  health->footer(kTlsFooter);
  return {health, [f](const server::ClientCredentials& tls) {
            return RunOn(f->server, tls,
                         [&](const ChannelPtr& c) { return Health(c, f->server, f->service); });
          }};
}

}  // namespace radsearch::client
