#include "server/common/identity.h"

#include <gtest/gtest.h>

namespace radsearch::server {
namespace {

TEST(IdentityTest, EveryRoleRoundTripsThroughItsName) {
  for (Role r : {Role::kDetector, Role::kOperator, Role::kAdmin}) {
    absl::StatusOr<Role> parsed = ParseRole(RoleName(r));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, r);
  }
  const absl::Status s = ParseRole("Admin").status();
  EXPECT_EQ(s.message(), "unknown role 'Admin'; roles: detector, operator, admin");
}

TEST(IdentityTest, EachRoleMayDoWhatTheOnesBeforeItMay) {
  const Identity ops{"ops", Role::kOperator};
  EXPECT_TRUE(Require(ops, Role::kDetector, "Observe").ok());
  EXPECT_TRUE(Require(ops, Role::kOperator, "SubmitLayout").ok());
  EXPECT_TRUE(absl::IsPermissionDenied(Require(ops, Role::kAdmin, "everything")));
}

}  // namespace
}  // namespace radsearch::server
