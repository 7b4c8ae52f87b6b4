#include "server/common/raw_message.h"

#include <grpcpp/support/proto_buffer_reader.h>

#include "absl/strings/str_cat.h"

namespace radsearch::server {

absl::Status ParseRaw(const grpc::ByteBuffer& bytes, google::protobuf::MessageLite* message) {
  grpc::ByteBuffer copy(bytes);  // The reader consumes its buffer; slices are shared, not copied.
  grpc::ProtoBufferReader reader(&copy);
  if (!reader.status().ok() || !message->ParseFromZeroCopyStream(&reader)) {
    return absl::InvalidArgumentError(
        absl::StrCat("the request (", bytes.Length(), " bytes) is not a ", message->GetTypeName()));
  }
  return absl::OkStatus();
}

absl::Status SerializeRaw(const google::protobuf::MessageLite& message, grpc::ByteBuffer* bytes) {
  std::string data;
  if (!message.SerializeToString(&data)) {
    return absl::InternalError(absl::StrCat("cannot serialize a ", message.GetTypeName()));
  }
  grpc::Slice slice(std::move(data));
  *bytes = grpc::ByteBuffer(&slice, 1);
  return absl::OkStatus();
}

}  // namespace radsearch::server
