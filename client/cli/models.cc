// radsearch models: the planner's model versions.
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

}  // namespace

struct ModelsFlags {
  std::string server = kPlannerAddress;
  bool json = false;
  std::string name;  // show: empty = the default model.
  int version = 0;   // show: 0 = the newest.
};

Command AddModelsCommand(CLI::App& tool) {
  auto f = std::make_shared<ModelsFlags>();
  CLI::App* models = tool.add_subcommand("models", "the planner's models: list | show NAME");
  models->require_subcommand(1);
  CLI::App* models_list = models->add_subcommand("list", "every loaded model version");
  CLI::App* models_show =
      models->add_subcommand("show", "one model version with its metadata (JSON)");
  models_show->add_option("name", f->name, "model name (default: the default model)");
  models_show->add_option("--version", f->version, "version; 0 = newest")
      ->capture_default_str()
      ->check(NonNegative());
  AddGroupOptions(models, f->server, f->json, "planner address", "RADSEARCH_PLANNER",
                  "JSON output of list (show always prints JSON)");
  return {models, [f, models_list](const server::ClientCredentials& tls) {
            return RunOn(f->server, tls, [&](const ChannelPtr& c) {
              return models_list->parsed() ? ModelsList(c, f->json)
                                           : ModelsShow(c, f->name, f->version);
            });
          }};
}

}  // namespace radsearch::client
