// Who a call comes from (server/common/auth.h settles it): a name and a role. Free of gRPC,
// so that the session and job managers can keep it.
#ifndef RADSEARCH_SERVER_COMMON_IDENTITY_H_
#define RADSEARCH_SERVER_COMMON_IDENTITY_H_

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace radsearch::server {

// Ordered: each role may do what the ones before it may.
//   detector: search calls (StartSearch, Observe, EndSearch, Survey), list policies and models.
//   operator: and submit fine-tune jobs, see, watch and cancel its own jobs (their layouts).
//   admin:    and see and cancel every job.
enum class Role { kDetector = 0, kOperator = 1, kAdmin = 2 };

const char* RoleName(Role role);
absl::StatusOr<Role> ParseRole(std::string_view name);

struct Identity {
  std::string name;
  Role role = Role::kDetector;
};

// OK when `who` holds `needed`; PERMISSION_DENIED naming the call, the identity and the role
// it would need otherwise.
absl::Status Require(const Identity& who, Role needed, std::string_view call);

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_IDENTITY_H_
