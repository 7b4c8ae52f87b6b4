// Requests that the services parse themselves. gRPC's own parsing answers bytes that are not
// the request with UNIMPLEMENTED (callback services) or an empty INTERNAL (synchronous ones),
// ends a stream as if the client had closed it, and logs none of it; a service whose methods
// take raw bytes (the generated WithRawCallbackMethod_*) parses them here instead and answers
// INVALID_ARGUMENT naming the message it expected.
#ifndef RADSEARCH_SERVER_COMMON_RAW_MESSAGE_H_
#define RADSEARCH_SERVER_COMMON_RAW_MESSAGE_H_

#include <google/protobuf/message_lite.h>
#include <grpcpp/server_context.h>
#include <grpcpp/support/byte_buffer.h>

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "server/common/status_util.h"

namespace radsearch::server {

// `bytes` parsed into `message`; INVALID_ARGUMENT ("the request is not a radsearch.v1.X")
// when they are not one.
absl::Status ParseRaw(const grpc::ByteBuffer& bytes, google::protobuf::MessageLite* message);

// `message` serialized into `bytes`; INTERNAL when it cannot be.
absl::Status SerializeRaw(const google::protobuf::MessageLite& message, grpc::ByteBuffer* bytes);

// Ends a raw unary call with `status` (from AnswerStatus) and, when it is OK, `response`,
// through `reactor`: the call's default reactor, which is taken once (null: take it now).
template <typename Response>
grpc::ServerUnaryReactor* FinishRaw(grpc::CallbackServerContext* ctx, std::string_view call,
                                    grpc::Status status, const Response& response,
                                    grpc::ByteBuffer* out,
                                    grpc::ServerUnaryReactor* reactor = nullptr) {
  if (status.ok()) {
    if (absl::Status s = SerializeRaw(response, out); !s.ok()) status = AnswerStatus(call, *ctx, s);
  }
  if (reactor == nullptr) reactor = ctx->DefaultReactor();
  reactor->Finish(status);
  return reactor;
}

// A raw unary call of a callback service: the request parsed from `in` (a refusal, logged,
// when it is not a `Request`), `handle(request, &response)` gives the answer (a grpc::Status
// from AnswerStatus), and the response goes into `out` when it is OK.
template <typename Request, typename Response, typename Handle>
grpc::ServerUnaryReactor* ServeRaw(grpc::CallbackServerContext* ctx, std::string_view call,
                                   const grpc::ByteBuffer* in, grpc::ByteBuffer* out,
                                   Handle handle) {
  Request request;
  Response response;
  absl::Status parsed = ParseRaw(*in, &request);
  const grpc::Status status =
      parsed.ok() ? handle(request, &response) : AnswerStatus(call, *ctx, parsed);
  return FinishRaw(ctx, call, status, response, out);
}

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_RAW_MESSAGE_H_
