#include "server/common/identity.h"

#include "absl/strings/str_cat.h"

namespace radsearch::server {

const char* RoleName(Role role) {
  switch (role) {
    case Role::kDetector:
      return "detector";
    case Role::kOperator:
      return "operator";
    case Role::kAdmin:
      return "admin";
  }
  return "unknown";
}

absl::StatusOr<Role> ParseRole(std::string_view name) {
  for (Role r : {Role::kDetector, Role::kOperator, Role::kAdmin}) {
    if (name == RoleName(r)) return r;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown role '", std::string(name), "'; roles: detector, operator, admin"));
}

absl::Status Require(const Identity& who, Role needed, std::string_view call) {
  if (static_cast<int>(who.role) >= static_cast<int>(needed)) return absl::OkStatus();
  return absl::PermissionDeniedError(absl::StrCat(std::string(call), " needs the role ",
                                                  RoleName(needed), " or above; '", who.name,
                                                  "' is a ", RoleName(who.role)));
}

}  // namespace radsearch::server
