#include "server/common/raw_message.h"

#include <gtest/gtest.h>

#include "radsearch/v1/radsearch.pb.h"
#include "tests/support/raw_call.h"

namespace radsearch::server {
namespace {

TEST(RawMessageTest, AMessageRoundTrips) {
  v1::ObserveRequest sent;
  sent.set_session_id("abc");
  sent.mutable_measurement()->set_counts(12);
  grpc::ByteBuffer bytes;
  ASSERT_TRUE(SerializeRaw(sent, &bytes).ok());
  v1::ObserveRequest back;
  ASSERT_TRUE(ParseRaw(bytes, &back).ok());
  EXPECT_EQ(back.session_id(), "abc");
  EXPECT_EQ(back.measurement().counts(), 12);
  // Parsing leaves the bytes as they were.
  v1::ObserveRequest again;
  ASSERT_TRUE(ParseRaw(bytes, &again).ok());
  EXPECT_EQ(again.session_id(), "abc");
}

TEST(RawMessageTest, BytesThatAreNotTheMessageAreInvalidArgument) {
  v1::StartSearchRequest r;
  const absl::Status s = ParseRaw(testing::Bytes(testing::kNotAMessage), &r);
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_EQ(s.message(), "the request (4 bytes) is not a radsearch.v1.StartSearchRequest");
  EXPECT_TRUE(ParseRaw(testing::Bytes(""), &r).ok());  // The empty message.
}

}  // namespace
}  // namespace radsearch::server
