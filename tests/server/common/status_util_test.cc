#include "server/common/status_util.h"

#include <grpcpp/server_context.h>
#include <gtest/gtest.h>

#include <string>

#include "tests/support/captured_log.h"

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

TEST(StatusUtilTest, AFailedAnswerIsLoggedWithItsCallAndReason) {
  const grpc::ServerContext ctx;  // Not in a call: its peer is empty.
  const testing::CapturedLog log;
  EXPECT_TRUE(AnswerStatus("Observe", ctx, absl::OkStatus()).ok());
  EXPECT_EQ(log.text(), "");

  const grpc::Status s =
      AnswerStatus("StartSearch", ctx, absl::InvalidArgumentError("start (5, 0) is a wall"));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "start (5, 0) is a wall");
  EXPECT_NE(log.text().find("[info] StartSearch from an unknown peer refused: INVALID_ARGUMENT: "
                            "start (5, 0) is a wall\n"),
            std::string::npos)
      << log.text();

  AnswerStatus("GetJob", ctx, absl::InternalError("journal unreadable"));
  EXPECT_NE(log.text().find("[error] GetJob from an unknown peer failed: INTERNAL: journal "
                            "unreadable\n"),
            std::string::npos)
      << log.text();

  // The message is logged as it is sent, bounded: it may echo what the client sent.
  AnswerStatus("StartSearch", ctx, absl::NotFoundError(std::string(5000, 'x')));
  EXPECT_LT(log.text().size(), 2 * kMaxStatusMessageLength);

  // A client that went away is no news.
  const std::string before = log.text();
  AnswerStatus("WatchJob", ctx, absl::CancelledError("client gone"));
  EXPECT_EQ(log.text(), before);
}

}  // namespace
}  // namespace radsearch::server
