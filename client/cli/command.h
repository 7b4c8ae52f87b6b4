// The `radsearch` commands: each declares its subcommand and options on the tool and says how
// it runs once parsed. One file per command in client/cli/; radsearch_main.cc adds them all.
#ifndef RADSEARCH_CLIENT_CLI_COMMAND_H_
#define RADSEARCH_CLIENT_CLI_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>

#include "server/common/tls.h"

namespace radsearch::client {

struct Command {
  CLI::App* app = nullptr;  // Its subcommand of the tool (parsed() once named).
  // Runs it with the tool's TLS options; the process's exit code.
  std::function<int(const server::ClientCredentials&)> run;
};

// Each adds its command to `tool`; the flags live as long as the returned run.
Command AddSearchCommand(CLI::App& tool);
Command AddSurveyCommand(CLI::App& tool);
Command AddEstimateCommand(CLI::App& tool);
Command AddPoliciesCommand(CLI::App& tool);
Command AddModelsCommand(CLI::App& tool);
Command AddHealthCommand(CLI::App& tool);
Command AddFinetuneCommand(CLI::App& tool);
Command AddJobsCommand(CLI::App& tool);
Command AddBenchCommand(CLI::App& tool);

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_CLI_COMMAND_H_
