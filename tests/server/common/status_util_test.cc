#include "server/common/status_util.h"

#include <grpcpp/server_context.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>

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
  RefillAnswerLogBudgets();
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

TEST(StatusUtilTest, AClientsTextCannotForgeALogLine) {
  RefillAnswerLogBudgets();
  const grpc::ServerContext ctx;
  const testing::CapturedLog log;
  const std::string session = "ab\n[2026-12-23 10:00:00.000] [info] session ab ended";
  AnswerStatus("Observe of session '" + session + "'", ctx,
               absl::NotFoundError("no live session '" + session + "'"));
  // One line, with the newline written out.
  const std::string text = log.text();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_NE(text.find("no live session 'ab\\n[2026-12-23"), std::string::npos) << text;
}

size_t CountOf(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(StatusUtilTest, AFloodOfRefusalsLogsABurstThenSaysHowManyWentUnlogged) {
  RefillAnswerLogBudgets();
  const grpc::ServerContext ctx;
  const testing::CapturedLog log;
  const absl::Status refused = absl::NotFoundError("no session 'x'");
  for (int i = 0; i < kAnswerLogBurst + 50; ++i) {
    // Every call is still answered in full; only its log line is left out.
    EXPECT_EQ(AnswerStatus("Observe", ctx, refused).error_message(), "no session 'x'");
  }
  EXPECT_EQ(CountOf(log.text(), "Observe from an unknown peer refused"),
            static_cast<size_t>(kAnswerLogBurst));

  // A fault has a budget of its own, so the flood cannot hide it.
  AnswerStatus("GetJob", ctx, absl::InternalError("journal unreadable"));
  EXPECT_EQ(CountOf(log.text(), "[error] GetJob from an unknown peer failed"), 1u);

  // A line comes back within a second; it tells of the ones left out.
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  AnswerStatus("Observe", ctx, refused);
  EXPECT_NE(log.text().find("refused: NOT_FOUND: no session 'x' (50 more refused calls before "
                            "this one were not logged: past a burst of 100 lines, they are "
                            "logged at 1 a second)\n"),
            std::string::npos)
      << log.text().substr(log.text().size() - 400);
}

TEST(StatusUtilTest, TheCallsLeftOutAtTheEndOfAFloodAreReportedWithoutAnotherCall) {
  RefillAnswerLogBudgets();
  const grpc::ServerContext ctx;
  const testing::CapturedLog log;
  LogUnloggedAnswers();
  EXPECT_EQ(log.text(), "");  // Nothing left out, nothing said.

  for (int i = 0; i < kAnswerLogBurst + 20; ++i) {
    AnswerStatus("Observe", ctx, absl::NotFoundError("no session 'x'"));
  }
  for (int i = 0; i < kAnswerLogBurst + 3; ++i) {
    AnswerStatus("GetJob", ctx, absl::InternalError("journal unreadable"));
  }
  LogUnloggedAnswers();
  EXPECT_NE(log.text().find("[info] 20 more refused calls were not logged: past a burst of 100 "
                            "lines, they are logged at 1 a second\n"),
            std::string::npos)
      << log.text().substr(log.text().size() - 400);
  EXPECT_NE(log.text().find("[error] 3 more failed calls were not logged"), std::string::npos);

  // Reported once: neither a second report nor the next logged call counts them again.
  const size_t before = log.text().size();
  LogUnloggedAnswers();
  EXPECT_EQ(log.text().size(), before);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  AnswerStatus("Observe", ctx, absl::NotFoundError("no session 'x'"));
  EXPECT_EQ(log.text().find("more refused calls before", before), std::string::npos)
      << log.text().substr(before);
}

}  // namespace
}  // namespace radsearch::server
