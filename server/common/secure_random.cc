#include "server/common/secure_random.h"

#include <openssl/rand.h>

#include "absl/strings/escaping.h"

namespace radsearch::server {

absl::StatusOr<std::string> SecureRandomHex(size_t bytes) {
  std::string raw(bytes, '\0');
  if (bytes > 0 &&
      RAND_bytes(reinterpret_cast<unsigned char*>(raw.data()), static_cast<int>(bytes)) != 1) {
    return absl::InternalError("the cryptographic random source failed");
  }
  return absl::BytesToHexString(raw);
}

}  // namespace radsearch::server
