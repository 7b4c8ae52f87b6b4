// Channels, and one blocking unary call with a deadline, its grpc::Status turned into
// absl::Status.
#ifndef RADSEARCH_CLIENT_CALL_H_
#define RADSEARCH_CLIENT_CALL_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/common/status_util.h"
#include "server/common/tls.h"

namespace radsearch::client {

// A channel to host:port without TLS (loopback and trusted networks); server::MakeTlsChannel
// makes one with TLS.
inline std::shared_ptr<grpc::Channel> MakeChannel(const std::string& address) {
  return *server::MakeTlsChannel(address, {});  // Without TLS it cannot fail.
}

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
