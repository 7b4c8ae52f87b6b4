#include "client/cli/job_output.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "client/cli/cli_common.h"
#include "server/common/proto_convert.h"

namespace radsearch::client {

nlohmann::json JobJson(const v1::Job& j) {
  nlohmann::json out = {{"job_id", j.job_id()},
                        {"state", server::JobStateName(j.state())},
                        {"base_model", j.request().base_model()},
                        {"base_version", j.request().base_version()},
                        {"layouts", j.request().layouts_size()},
                        {"episodes_done", j.episodes_done()},
                        {"episodes_total", j.episodes_total()},
                        {"elapsed_seconds", j.elapsed_seconds()},
                        {"eta_seconds", j.eta_seconds()},
                        {"mean_reward", j.mean_reward()},
                        {"message", j.message()},
                        {"created", j.created()}};
  if (!j.result_model().empty()) {
    out["result_model"] = j.result_model();
    out["result_version"] = j.result_version();
  }
  if (!j.evaluation_json().empty()) out["evaluation"] = nlohmann::json::parse(j.evaluation_json());
  return out;
}

std::string Bar(double fraction, int width) {
  const int n = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * width));
  return "[" + std::string(static_cast<size_t>(n), '#') +
         std::string(static_cast<size_t>(width - n), '.') + "]";
}

void PrintJobLine(const v1::Job& j, bool tty) {
  const double f = j.episodes_total() > 0 ? static_cast<double>(j.episodes_done()) /
                                                static_cast<double>(j.episodes_total())
                                          : 0.0;
  std::fprintf(stderr, "%s%s %-9s %s %lld/%lld episodes, reward %.2f, %.0f s, ETA %.0f s%s",
               tty ? "\r\033[K" : "", j.job_id().c_str(), server::JobStateName(j.state()).c_str(),
               Bar(f, 30).c_str(), static_cast<long long>(j.episodes_done()),
               static_cast<long long>(j.episodes_total()), j.mean_reward(), j.elapsed_seconds(),
               j.eta_seconds(), tty ? "" : "\n");
  std::fflush(stderr);
}

int WatchJob(TrainerClient& client, const std::string& id, bool json) {
  const bool tty = isatty(STDERR_FILENO);
  absl::StatusOr<v1::Job> last = client.Watch(id, [&](const v1::Job& j) { PrintJobLine(j, tty); });
  if (tty) std::fprintf(stderr, "\n");
  if (!last.ok()) return Fail(last.status());
  if (json) {
    PrintJson(JobJson(*last));
  } else {
    std::printf("%s %s: %s\n", last->job_id().c_str(), server::JobStateName(last->state()).c_str(),
                last->message().c_str());
    if (!last->evaluation_json().empty()) {
      std::printf("evaluation (base vs tuned):\n%s\n",
                  nlohmann::json::parse(last->evaluation_json()).dump(2).c_str());
    }
  }
  return last->state() == v1::JOB_STATE_SUCCEEDED ? 0 : 1;
}

}  // namespace radsearch::client
