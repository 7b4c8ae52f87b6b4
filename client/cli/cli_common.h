// What the `radsearch` commands share: the tool's name, error lines, the planner options of
// search and survey, and the lines they print. Each command lives in a file of its own
// (client/cli/<command>.cc) and adds itself to the tool through client/cli/command.h.
#ifndef RADSEARCH_CLIENT_CLI_CLI_COMMON_H_
#define RADSEARCH_CLIENT_CLI_CLI_COMMON_H_

#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/planner_client.h"
#include "models/estimate/ml_estimator.h"
#include "radsearch/v1/radsearch.grpc.pb.h"
#include "server/common/tls.h"

namespace radsearch::client {

inline constexpr char kTool[] = "radsearch";
inline constexpr char kTlsFooter[] =
    "TLS: --tls, --tls-ca FILE, --tls-cert FILE, --tls-key FILE, --tls-server-name NAME (see "
    "radsearch --help; RADSEARCH_TLS, RADSEARCH_TLS_CA, ... set them too); without them the call "
    "is plaintext. --token-file FILE (RADSEARCH_TOKEN_FILE) sends a bearer token.";
inline constexpr char kPlannerAddress[] = "127.0.0.1:50051";
inline constexpr char kTrainerAddress[] = "127.0.0.1:50052";

using ChannelPtr = std::shared_ptr<grpc::Channel>;

// One line on stderr: the message and its code, and what to check for a server that cannot be
// reached (the gRPC message names the address tried, and a failed TLS handshake) or that does
// not serve the call (the other of the two servers: gRPC gives no message then). Returns 1.
int Fail(const absl::Status& status);

void PrintJson(const nlohmann::json& j);

// Runs `command` on a channel to `address` with the tool's TLS options; its exit code, or
// Fail's where no channel can be made.
int RunOn(const std::string& address, const server::ClientCredentials& tls,
          const std::function<int(const ChannelPtr&)>& command);

// --server of a command: the address (its default shown in --help), from `env` where the
// command line does not give it.
void AddServerOption(CLI::App* command, std::string& address, const char* what, const char* env);

// --server and --json of a command group (models, jobs), which its actions pass up (the
// tool's fallthrough), so that they go before or after the action; each action's footer says
// so.
void AddGroupOptions(CLI::App* group, std::string& server, bool& json, const char* what,
                     const char* env, const char* json_what);

// What search and survey ask the planner for.
struct PlanFlags {
  std::string server = kPlannerAddress;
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
void AddPlanOptions(CLI::App* command, PlanFlags& f, const std::string& seed_help);

RemoteSearchOptions PlanOptions(const PlanFlags& f);

// "move 3 at (1, 2): 31 counts; estimate (...) +- (...) m, 900 cps; P(source within 0.75 m)
// 0.12": the latest measurement and the planner's answer to it.
std::string StepLine(const Measurement& m, const v1::Guidance& g);

// " (model dqn-10x10/2)", or "" for a policy without a model.
std::string ModelNote(const v1::StartSearchResponse& started);

// A line saying how often the planner lost the session, where it did.
void PrintResumed(int resumed);

// The last line of a survey or an estimate.
void PrintFinalEstimate(const std::optional<SourceEstimate>& estimate);

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_CLI_CLI_COMMON_H_
