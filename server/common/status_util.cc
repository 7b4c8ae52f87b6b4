#include "server/common/status_util.h"

#include <spdlog/spdlog.h>

#include <string>

#include "absl/strings/str_cat.h"
#include "server/common/log_budget.h"
#include "server/common/log_text.h"

namespace radsearch::server {
namespace {

LogBudget& AnswerLogBudget(bool fault) {
  static LogBudget refusals({kAnswerLogBurst, kAnswerLogLinesPerSecond});
  static LogBudget faults({kAnswerLogBurst, kAnswerLogLinesPerSecond});
  return fault ? faults : refusals;
}

spdlog::level::level_enum AnswerLogLevel(bool fault) {
  return fault ? spdlog::level::err : spdlog::level::info;
}

const char* AnswerVerb(bool fault) { return fault ? "failed" : "refused"; }

// "N more refused calls<when> were not logged: ...", for N calls the budget left out.
std::string UnloggedCalls(int64_t unlogged, bool fault, std::string_view when) {
  return fmt::format(
      "{} more {} calls{} were not logged: past a burst of {} lines, they are logged at {:g} a "
      "second",
      unlogged, AnswerVerb(fault), when, kAnswerLogBurst, kAnswerLogLinesPerSecond);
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
    const spdlog::level::level_enum level = AnswerLogLevel(fault);
    int64_t unlogged = 0;
    if (!spdlog::should_log(level) || !AnswerLogBudget(fault).Take(&unlogged)) return answer;
    std::string peer = ctx.peer();
    if (peer.empty()) peer = "an unknown peer";
    const std::string flood =
        unlogged > 0 ? absl::StrCat(" (", UnloggedCalls(unlogged, fault, " before this one"), ")")
                     : "";
    // The call's name and the message may echo what the client sent: escaped, one line.
    spdlog::log(level, "{} from {} {}: {}: {}{}", LogSafe(call), LogSafe(peer), AnswerVerb(fault),
                absl::StatusCodeToString(status.code()), LogSafe(answer.error_message()), flood);
  }
  return answer;
}

void LogUnloggedAnswers() {
  for (const bool fault : {false, true}) {
    const int64_t unlogged = AnswerLogBudget(fault).TakeUnlogged();
    if (unlogged > 0) spdlog::log(AnswerLogLevel(fault), "{}", UnloggedCalls(unlogged, fault, ""));
  }
}

void RefillAnswerLogBudgets() {
  AnswerLogBudget(false).Refill();
  AnswerLogBudget(true).Refill();
}

}  // namespace radsearch::server
