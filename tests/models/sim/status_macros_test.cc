#include "models/sim/status_macros.h"

#include <gtest/gtest.h>

#include "absl/status/statusor.h"

namespace radsearch {
namespace {

absl::Status FailsAtSecond(int* reached) {
  RADSEARCH_RETURN_IF_ERROR(absl::OkStatus());
  *reached = 1;
  RADSEARCH_RETURN_IF_ERROR(absl::InternalError("second"));
  *reached = 2;
  return absl::OkStatus();
}

absl::StatusOr<int> Twice(const absl::Status& s) {
  RADSEARCH_RETURN_IF_ERROR(s);
  return 2;
}

TEST(StatusMacrosTest, ReturnIfErrorReturnsTheFirstError) {
  int reached = 0;
  EXPECT_EQ(FailsAtSecond(&reached).message(), "second");
  EXPECT_EQ(reached, 1);
}

TEST(StatusMacrosTest, WorksInFunctionsReturningStatusOr) {
  EXPECT_EQ(*Twice(absl::OkStatus()), 2);
  EXPECT_TRUE(absl::IsNotFound(Twice(absl::NotFoundError("x")).status()));
}

}  // namespace
}  // namespace radsearch
