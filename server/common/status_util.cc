#include "server/common/status_util.h"

#include <spdlog/spdlog.h>

#include <string>

#include "server/common/log_budget.h"

namespace radsearch::server {
namespace {

LogBudget& AnswerLogBudget(bool fault) {
  static LogBudget refusals({kAnswerLogBurst, kAnswerLogLinesPerSecond});
  static LogBudget faults({kAnswerLogBurst, kAnswerLogLinesPerSecond});
  return fault ? faults : refusals;
}

}  // namespace

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  std::string message(status.message());
  if (message.size() > kMaxStatusMessageLength) {
    message.resize(kMaxStatusMessageLength - 3);
    message += "...";
  }
  // absl and gRPC share the canonical code numbers.
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), message);
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

grpc::Status AnswerStatus(std::string_view call, const grpc::ServerContextBase& ctx,
                          const absl::Status& status) {
  grpc::Status answer = ToGrpcStatus(status);
  if (!status.ok() && !absl::IsCancelled(status)) {
    const bool fault =
        absl::IsInternal(status) || absl::IsUnknown(status) || absl::IsDataLoss(status);
    const spdlog::level::level_enum level = fault ? spdlog::level::err : spdlog::level::info;
    int64_t unlogged = 0;
    if (!spdlog::should_log(level) || !AnswerLogBudget(fault).Take(&unlogged)) return answer;
    std::string peer = ctx.peer();
    if (peer.empty()) peer = "an unknown peer";
    const char* verb = fault ? "failed" : "refused";
    std::string flood;
    if (unlogged > 0) {
      flood = fmt::format(
          " ({} more {} calls before this one were not logged: past a burst of {} lines, they are "
          "logged at {:g} a second)",
          unlogged, verb, kAnswerLogBurst, kAnswerLogLinesPerSecond);
    }
    // The message as sent, so bounded: it may echo what the client sent.
    spdlog::log(level, "{} from {} {}: {}: {}{}", call, peer, verb,
                absl::StatusCodeToString(status.code()), answer.error_message(), flood);
  }
  return answer;
}

void RefillAnswerLogBudgets() {
  AnswerLogBudget(false).Refill();
  AnswerLogBudget(true).Refill();
}

}  // namespace radsearch::server
