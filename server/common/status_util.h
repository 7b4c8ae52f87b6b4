// absl::Status inside, grpc::Status at the edge: the one place they meet.
#ifndef RADSEARCH_SERVER_COMMON_STATUS_UTIL_H_
#define RADSEARCH_SERVER_COMMON_STATUS_UTIL_H_

#include <grpcpp/server_context.h>
#include <grpcpp/support/status.h>

#include <string_view>

#include "absl/status/status.h"
#include "common/status_macros.h"  // RADSEARCH_RETURN_IF_ERROR, re-exported.

namespace radsearch::server {

// Longest message sent to a client; longer ones are cut with "...".
inline constexpr size_t kMaxStatusMessageLength = 1024;

// The same code and message (bounded by kMaxStatusMessageLength).
grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

// How many failed calls AnswerStatus logs: a burst of lines at once, then a steady rate, for
// refusals and faults apart, so that a client looping on a refused call cannot flood the log
// or hide a fault. The next line logged says how many were not.
inline constexpr int kAnswerLogBurst = 100;
inline constexpr double kAnswerLogLinesPerSecond = 1.0;

// ToGrpcStatus for a server's answer to `call` ("StartSearch"), logging the call when it fails:
// its name, the client's address and the status, at info for a request the server refuses and
// at error for a fault of the server's own (INTERNAL, UNKNOWN, DATA_LOSS), within the budgets
// above. A call the client cancelled (CANCELLED) is not logged. Thread-safe.
grpc::Status AnswerStatus(std::string_view call, const grpc::ServerContextBase& ctx,
                          const absl::Status& status);

// Logs how many failed calls AnswerStatus left out since its last line of each kind, which
// the next line logged would otherwise report: a server calls it now and then and as it stops,
// so that the end of a flood is counted too. Logs nothing when none were left out.
void LogUnloggedAnswers();

// Both of AnswerStatus's budgets full again (for tests that count its lines).
void RefillAnswerLogBudgets();

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_STATUS_UTIL_H_
