// How finetune and jobs show a trainer job: JSON, a progress line, and a watch to its end.
#ifndef RADSEARCH_CLIENT_CLI_JOB_OUTPUT_H_
#define RADSEARCH_CLIENT_CLI_JOB_OUTPUT_H_

#include <nlohmann/json.hpp>
#include <string>

#include "client/trainer_client.h"
#include "radsearch/v1/radsearch.pb.h"

namespace radsearch::client {

nlohmann::json JobJson(const v1::Job& j);

// "[####......]": `fraction` (clamped to 0..1) of `width` characters.
std::string Bar(double fraction, int width);

// One progress line on stderr; on a terminal (`tty`) it redraws the line.
void PrintJobLine(const v1::Job& j, bool tty);

// Follows job `id` to its end with a progress line, then prints it (JSON with `json`). Exit
// code 0 when it succeeded.
int WatchJob(TrainerClient& client, const std::string& id, bool json);

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_CLI_JOB_OUTPUT_H_
