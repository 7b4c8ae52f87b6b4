// absl::Status inside, grpc::Status at the edge: the one place they meet.
#ifndef RADSEARCH_SERVER_COMMON_STATUS_UTIL_H_
#define RADSEARCH_SERVER_COMMON_STATUS_UTIL_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace radsearch::server {

// Longest message sent to a client; longer ones are cut with "...".
inline constexpr size_t kMaxStatusMessageLength = 1024;

// The same code and message (bounded by kMaxStatusMessageLength).
grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace radsearch::server

// Returns the status of `expr` from the enclosing function when it is not OK.
#define RADSEARCH_RETURN_IF_ERROR(expr)                    \
  do {                                                     \
    const absl::Status radsearch_status_ = (expr);         \
    if (!radsearch_status_.ok()) return radsearch_status_; \
  } while (0)

#endif  // RADSEARCH_SERVER_COMMON_STATUS_UTIL_H_
