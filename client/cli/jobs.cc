// radsearch jobs: list, show, watch and cancel the trainer's jobs.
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
#include "client/cli/job_output.h"
#include "common/command_line.h"
#include "server/common/proto_convert.h"

namespace radsearch::client {
namespace {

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

}  // namespace

struct JobsFlags {
  std::string server = kTrainerAddress;
  bool json = false;
  std::string action;  // list, show, watch or cancel.
  std::string id;
};

Command AddJobsCommand(CLI::App& tool) {
  auto f = std::make_shared<JobsFlags>();
  CLI::App* jobs =
      tool.add_subcommand("jobs", "the trainer's jobs: list | show ID | watch ID | cancel ID");
  jobs->require_subcommand(1);
  for (const char* action : {"list", "show", "watch", "cancel"}) {
    CLI::App* sub = jobs->add_subcommand(
        action, std::string(action) + (std::string(action) == "list" ? " every job" : " one job"));
    if (std::string(action) != "list") sub->add_option("job_id", f->id, "job id")->required();
    sub->callback([f, action] { f->action = action; });
  }
  AddGroupOptions(jobs, f->server, f->json, "trainer address", "RADSEARCH_TRAINER", "JSON output");
  return {jobs, [f](const server::ClientCredentials& tls) {
            return RunOn(f->server, tls,
                         [&](const ChannelPtr& c) { return Jobs(c, f->action, f->id, f->json); });
          }};
}

}  // namespace radsearch::client
