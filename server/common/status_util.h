// absl::Status inside, grpc::Status at the edge: the one place they meet.
#ifndef RADSEARCH_SERVER_COMMON_STATUS_UTIL_H_
#define RADSEARCH_SERVER_COMMON_STATUS_UTIL_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"
#include "models/sim/status_macros.h"  // RADSEARCH_RETURN_IF_ERROR, re-exported.

namespace radsearch::server {

// Longest message sent to a client; longer ones are cut with "...".
inline constexpr size_t kMaxStatusMessageLength = 1024;

// The same code and message (bounded by kMaxStatusMessageLength).
grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_STATUS_UTIL_H_
