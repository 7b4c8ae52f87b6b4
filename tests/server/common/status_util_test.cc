#include "server/common/status_util.h"

#include <gtest/gtest.h>

#include <string>

namespace radsearch::server {
namespace {

TEST(StatusUtilTest, KeepsCodeAndMessage) {
  const grpc::Status s = ToGrpcStatus(absl::NotFoundError("no session 'x'"));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(s.error_message(), "no session 'x'");
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
  for (const absl::Status& a : {absl::InvalidArgumentError("a"), absl::FailedPreconditionError("b"),
                                absl::ResourceExhaustedError("c"), absl::UnavailableError("d")}) {
    EXPECT_EQ(FromGrpcStatus(ToGrpcStatus(a)), a);
  }
}

TEST(StatusUtilTest, BoundsLongMessages) {
  const grpc::Status s = ToGrpcStatus(absl::InvalidArgumentError(std::string(5000, 'x')));
  EXPECT_EQ(s.error_message().size(), kMaxStatusMessageLength);
  EXPECT_EQ(s.error_message().substr(s.error_message().size() - 3), "...");
}

}  // namespace
}  // namespace radsearch::server
