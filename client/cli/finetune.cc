// radsearch finetune: submit wall layouts to the trainer.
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

}  // namespace

Command AddFinetuneCommand(CLI::App& tool) {
  auto f = std::make_shared<FineTuneFlags>();
  CLI::App* finetune =
      tool.add_subcommand("finetune",
                          "submit wall layouts to the trainer: it fine-tunes a model on them and "
                          "publishes a new version the planner then uses for those layouts");
  AddServerOption(finetune, f->server, "trainer address", "RADSEARCH_TRAINER");
  finetune
      ->add_option("--layout", f->layouts,
                   LayoutHelp("a wall layout to fine-tune on (repeat for several)"))
      ->required();
  finetune
      ->add_option("--episodes", f->episodes,
                   "training episodes (searches played, for a detector-window base such as "
                   "dqn-sites); 0 = the trainer's default: 6000, or 160 searches")
      ->capture_default_str()
      ->check(NonNegative());
  AddSeedOption(*finetune, &f->seed, "training seed; 0 = the recipe's")->capture_default_str();
  finetune->add_option("--base", f->base, "base model; default: the trainer's default");
  finetune->add_option("--base-version", f->base_version, "base version; 0 = newest")
      ->capture_default_str()
      ->check(NonNegative());
  finetune->add_option("--output-model", f->output_model,
                       "name to publish under; default: the base's");
  finetune->add_flag("--wait", f->wait, "follow the job with a progress bar until it ends");
  finetune->add_flag("--json", f->json, "JSON output");

  finetune->footer(kTlsFooter);
  return {finetune, [f](const server::ClientCredentials& tls) {
            f->tls_args =
                absl::StrCat(tls.tls ? " --tls" : "", tls.ca_file.empty() ? "" : " --tls-ca ",
                             tls.ca_file, tls.cert_file.empty() ? "" : " --tls-cert ",
                             tls.cert_file, tls.key_file.empty() ? "" : " --tls-key ", tls.key_file,
                             tls.server_name.empty() ? "" : " --tls-server-name ", tls.server_name);
            return RunOn(f->server, tls, [&](const ChannelPtr& c) { return FineTune(c, *f); });
          }};
}

}  // namespace radsearch::client
