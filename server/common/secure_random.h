// Unguessable identifiers, from the operating system's cryptographic random source.
#ifndef RADSEARCH_SERVER_COMMON_SECURE_RANDOM_H_
#define RADSEARCH_SERVER_COMMON_SECURE_RANDOM_H_

#include <cstddef>
#include <string>

#include "absl/status/statusor.h"

namespace radsearch::server {

// `bytes` random bytes (OpenSSL's RAND_bytes, seeded by the kernel) as 2 x `bytes` lower-case
// hex digits. INTERNAL in the unlikely case the source fails: never a weaker fallback.
absl::StatusOr<std::string> SecureRandomHex(size_t bytes);

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_SECURE_RANDOM_H_
