// TLS for the servers and their clients, from PEM files: server certificates, optional
// client certificates (mutual TLS), and the roots that verify either side.
#ifndef RADSEARCH_SERVER_COMMON_TLS_H_
#define RADSEARCH_SERVER_COMMON_TLS_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace radsearch::server {

// A server's TLS settings. All empty: plaintext.
struct ServerTls {
  std::string cert_file;       // PEM certificate chain the server presents.
  std::string key_file;        // PEM private key of that certificate.
  std::string client_ca_file;  // Non-empty: mutual TLS; a client must present a certificate
                               // that these PEM roots verify, or its calls fail.
  bool enabled() const {
    return !cert_file.empty() || !key_file.empty() || !client_ca_file.empty();
  }
  // "plaintext", "TLS" or "TLS, client certificates required", for the logs.
  std::string Describe() const;
};

// Plaintext credentials for empty settings. INVALID_ARGUMENT for a certificate without its
// key or the other way round, or a client CA without a server certificate; FAILED_PRECONDITION
// or NOT_FOUND, naming the file, for a file that cannot be read or holds no PEM block.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerTls& tls);

// What a client presents: its TLS settings and, apart from them, a bearer token.
struct ClientCredentials {
  bool tls = false;         // Use TLS; any of the fields below also turns it on.
  std::string ca_file;      // PEM roots that verify the server; empty: the system's roots.
  std::string cert_file;    // PEM certificate for a server that requires one (mutual TLS).
  std::string key_file;     // PEM private key of cert_file.
  std::string server_name;  // Name to check in the server's certificate, where the address
                            // does not hold it (e.g. an IP address the certificate lacks).
  // A file whose text (surrounding white space dropped) is sent as "authorization: Bearer
  // TEXT" with every call, over TLS or plaintext; empty: none (server/common/auth.h).
  std::string token_file;
  // Whether the calls go over TLS.
  bool enabled() const {
    return tls || !ca_file.empty() || !cert_file.empty() || !key_file.empty() ||
           !server_name.empty();
  }
};

// A channel to host:port: plaintext, or TLS per `tls`, with the bearer token of
// `tls.token_file` on every call. Errors as MakeServerCredentials's, and FAILED_PRECONDITION
// or NOT_FOUND, naming the file, for a token file that cannot be read or is empty.
absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeClientChannel(const std::string& address,
                                                                 const ClientCredentials& tls);

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_TLS_H_
