#include "common/status_macros.h"

#include <gtest/gtest.h>

#include <memory>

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

absl::StatusOr<std::unique_ptr<int>> MakeInt(int v) {
  if (v < 0) return absl::InvalidArgumentError("negative");
  return std::make_unique<int>(v);
}

// Declares with ASSIGN_OR_RETURN, then assigns to an existing variable with it.
absl::StatusOr<int> SumOf(int a, int b, int* calls) {
  ++*calls;
  RADSEARCH_ASSIGN_OR_RETURN(std::unique_ptr<int> x, MakeInt(a));
  int y = 0;
  RADSEARCH_ASSIGN_OR_RETURN(
      y, absl::StatusOr<int>(b < 0 ? absl::StatusOr<int>(absl::NotFoundError("b"))
                                   : absl::StatusOr<int>(b)));
  return *x + y;
}

TEST(StatusMacrosTest, AssignOrReturnAssignsTheValue) {
  int calls = 0;
  EXPECT_EQ(*SumOf(2, 3, &calls), 5);
  EXPECT_EQ(calls, 1);
}

TEST(StatusMacrosTest, AssignOrReturnReturnsTheFirstError) {
  int calls = 0;
  EXPECT_EQ(SumOf(-1, 3, &calls).status().message(), "negative");
  EXPECT_TRUE(absl::IsNotFound(SumOf(1, -3, &calls).status()));
}

TEST(StatusMacrosTest, AssignOrReturnMovesOutAMoveOnlyValue) {
  auto f = []() -> absl::Status {
    RADSEARCH_ASSIGN_OR_RETURN(auto p, MakeInt(7));
    return *p == 7 ? absl::OkStatus() : absl::InternalError("wrong value");
  };
  EXPECT_TRUE(f().ok());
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
