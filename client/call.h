// Channels, and one blocking unary call with a deadline, its grpc::Status turned into
// absl::Status.
#ifndef RADSEARCH_CLIENT_CALL_H_
#define RADSEARCH_CLIENT_CALL_H_

#include <grpcpp/grpcpp.h>
#include <stdlib.h>

#include <chrono>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/common/status_util.h"
#include "server/common/tls.h"

namespace radsearch::client {

// A channel to host:port without TLS (loopback and trusted networks); server::MakeClientChannel
// makes one with TLS.
inline std::shared_ptr<grpc::Channel> MakeChannel(const std::string& address) {
  return *server::MakeClientChannel(address, {});  // Without TLS it cannot fail.
}

// gRPC's C++ client reads a connection with no call in flight only every 5 s (its backup
// poller), so a server that shuts down waits up to that long for such a client to see its
// GOAWAY, and a planner restart is held up by every idle survey. This makes it every
// `interval_ms` for this process, unless GRPC_CLIENT_CHANNEL_BACKUP_POLL_INTERVAL_MS is set
// already. gRPC reads the setting when it starts, so this must come before any channel.
inline void PollIdleConnectionsEvery(int interval_ms) {
  setenv("GRPC_CLIENT_CHANNEL_BACKUP_POLL_INTERVAL_MS", std::to_string(interval_ms).c_str(),
         /*overwrite=*/0);
}

// The header that carries a call's session id beside the request, so that a proxy in front of
// planner replicas sends a search's calls to one of them while it is up (deploy/proxy).
inline constexpr char kSessionHeader[] = "radsearch-session";

// `call(ClientContext*, Response*)` makes the RPC and returns its grpc::Status.
template <typename Response, typename Call>
absl::StatusOr<Response> UnaryCall(double deadline_seconds, Call call) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(static_cast<long>(deadline_seconds * 1000)));
  Response response;
  const grpc::Status status = call(&ctx, &response);
  if (!status.ok()) return server::FromGrpcStatus(status);
  return response;
}

}  // namespace radsearch::client

#endif  // RADSEARCH_CLIENT_CALL_H_
