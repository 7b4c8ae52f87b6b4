// radsearch: the command-line client of the planner and trainer servers. Each command lives in
// client/cli/<command>.cc.
#include <CLI/CLI.hpp>
#include <optional>
#include <vector>

#include "client/call.h"
#include "client/cli/cli_common.h"
#include "client/cli/command.h"
#include "common/command_line.h"
#include "server/common/grpc_server.h"
#include "server/common/tls.h"

namespace radsearch::client {
namespace {

int Main(int argc, char** argv) {
  // A failed call's message already holds what gRPC says (a refused TLS handshake, say).
  server::SilenceGrpcLogs();
  CLI::App app{
      "radsearch: the client of the radsearch planner (search, survey, policies, models, health, "
      "bench) and trainer (finetune, jobs) servers; estimate runs here, with no server.\n"
      "Planner commands take --server host:port (default 127.0.0.1:50051), trainer commands "
      "--server of the trainer (default 127.0.0.1:50052); RADSEARCH_PLANNER and RADSEARCH_TRAINER "
      "set them for every command. Calls are plaintext unless a --tls option is given (before "
      "or after the command, or in its RADSEARCH_TLS* variable); --token-file sends a bearer token "
      "to a server that asks for one."};
  app.require_subcommand(1);
  AddVersionFlag(app, kTool);
  // The TLS and token options belong to the whole tool; the commands pass them up.
  app.fallthrough();
  server::ClientCredentials tls;  // And the token.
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
  app.add_option("--token-file", tls.token_file,
                 "file holding a bearer token to send with every call, for a server with an auth "
                 "file (docs/security.md)")
      ->envname("RADSEARCH_TOKEN_FILE");

  const std::vector<Command> commands = {
      AddSearchCommand(app),   AddSurveyCommand(app), AddEstimateCommand(app),
      AddPoliciesCommand(app), AddModelsCommand(app), AddHealthCommand(app),
      AddFinetuneCommand(app), AddJobsCommand(app),   AddBenchCommand(app)};
  if (std::optional<int> code = ParseCommandLine(app, argc, argv, kTool)) return *code;
  for (const Command& command : commands) {
    if (command.app->parsed()) return command.run(tls);
  }
  return 2;
}

}  // namespace
}  // namespace radsearch::client

int main(int argc, char** argv) {
  radsearch::client::PollIdleConnectionsEvery(100);
  return radsearch::RunToolMain("radsearch", radsearch::client::Main, argc, argv);
}
