// Who is calling and what they may do. Every call of both servers is authenticated here:
// by a bearer token ("authorization: Bearer TOKEN" metadata) or by the client certificate
// that mutual TLS verified, against the identities of an auth file; the role of the identity
// then decides what the call may do (Require).
//
// The auth file (--auth-file) is JSON:
//   {"identities": [
//      {"name": "rover-7",   "role": "detector", "token_sha256": "<64 hex digits>"},
//      {"name": "survey-ops", "role": "operator", "certificate": "survey-ops.example.org"},
//      {"name": "root",      "role": "admin",    "token_sha256": "...", "certificate": "..."}],
//    "anonymous": "detector"}
// A token is stored as the SHA-256 of its text (`printf %s TOKEN | sha256sum`), so the file
// holds no secret; a token is compared with every identity's digest in constant time. A
// certificate matches its subject's common name or any of its subject alternative names.
// "anonymous" (optional) is the role of a caller with neither; without it such a caller is
// refused with UNAUTHENTICATED. A token that matches no identity is refused, even where
// anonymous callers are let in.
//
// Without an auth file the server is open: every caller is an admin named by its client
// certificate (its common name) where mutual TLS gives one, else "anonymous". That is the
// default on loopback; a server that listens beyond loopback with it says so at start.
#ifndef RADSEARCH_SERVER_COMMON_AUTH_H_
#define RADSEARCH_SERVER_COMMON_AUTH_H_

#include <grpcpp/server_context.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "server/common/identity.h"
#include "server/common/tls.h"

namespace radsearch::server {

class Authenticator {
 public:
  // Open: every caller is an admin (see the file comment).
  Authenticator() = default;
  // Reads an auth file. INVALID_ARGUMENT naming the entry for a bad one (unknown role, a
  // digest that is not 64 hex digits, a name used twice, an identity with no credential),
  // NOT_FOUND / FAILED_PRECONDITION for a file that cannot be read.
  static absl::StatusOr<Authenticator> FromFile(const std::string& path);
  // The same from the file's text.
  static absl::StatusOr<Authenticator> FromJson(std::string_view text);

  // The caller of the call `ctx` belongs to. UNAUTHENTICATED for a token that matches no
  // identity, a certificate that matches none, or no credential where anonymous callers are
  // refused; the message says which, never which identities exist.
  absl::StatusOr<Identity> Authenticate(const grpc::ServerContextBase& ctx) const;

  bool open() const { return !configured_; }
  // Whether some identity signs in with a client certificate.
  bool uses_certificates() const;
  // "open: ..." or "3 identities (2 with tokens, 1 with certificates), anonymous callers: refused".
  std::string Describe() const;

 private:
  struct Entry {
    Identity identity;
    std::optional<std::array<unsigned char, 32>> token_sha256;
    std::string certificate;  // Empty: none.
  };
  bool configured_ = false;
  std::vector<Entry> entries_;
  std::optional<Role> anonymous_;
};

// The authenticator a server with these flags runs: open for an empty `auth_file`, else the
// file's. INVALID_ARGUMENT, besides FromFile's, for a file that lists certificates on a server
// that asks for none (no --tls-client-ca).
absl::StatusOr<Authenticator> LoadAuthenticator(const std::string& auth_file, const ServerTls& tls);

// Authenticate, then Require: the caller of `ctx` when it may make `call`.
absl::StatusOr<Identity> Authorize(const Authenticator& auth, const grpc::ServerContextBase& ctx,
                                   Role needed, std::string_view call);

// The SHA-256 of `text` as 64 lower-case hex digits (how an auth file stores a token).
std::string Sha256Hex(std::string_view text);

// Whether a listen address ("127.0.0.1:50051", "[::1]:0", "localhost:7") reaches only this
// machine.
bool IsLoopbackAddress(std::string_view listen);

// Logs, at warn, what an open server or bearer tokens over plaintext expose to the network
// when `listen` reaches beyond loopback; `server_name` is "planner" or "trainer".
void WarnAboutExposure(std::string_view server_name, std::string_view listen,
                       const Authenticator& auth, bool tls);

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_AUTH_H_
