#include "server/common/tls.h"

#include <grpcpp/support/client_interceptor.h>

#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "models/nn/binary_io.h"

namespace radsearch::server {
namespace {

// The file's text, which must hold a PEM block; `what` names the flag it came from.
absl::StatusOr<std::string> ReadPem(const std::string& path, const std::string& what) {
  absl::StatusOr<std::string> text = nn::ReadFile(path);
  if (!text.ok())
    return absl::Status(text.status().code(), absl::StrCat(what, ": ", text.status().message()));
  if (!absl::StrContains(*text, "-----BEGIN ")) {
    return absl::FailedPreconditionError(absl::StrCat(what, ": ", path, " holds no PEM block"));
  }
  return text;
}

// Reads a certificate chain and its private key (--tls-cert, --tls-key), both or neither.
absl::Status ReadPair(const std::string& cert_file, const std::string& key_file, std::string* cert,
                      std::string* key) {
  if (cert_file.empty() != key_file.empty()) {
    return absl::InvalidArgumentError(
        "--tls-cert / --tls-key: a certificate needs its private key and the other way round");
  }
  if (cert_file.empty()) return absl::OkStatus();
  absl::StatusOr<std::string> c = ReadPem(cert_file, "--tls-cert");
  if (!c.ok()) return c.status();
  absl::StatusOr<std::string> k = ReadPem(key_file, "--tls-key");
  if (!k.ok()) return k.status();
  *cert = *std::move(c);
  *key = *std::move(k);
  return absl::OkStatus();
}

}  // namespace

std::string ServerTls::Describe() const {
  if (!enabled()) return "plaintext";
  return client_ca_file.empty() ? "TLS" : "TLS, client certificates required";
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerTls& tls) {
  if (!tls.enabled()) return grpc::InsecureServerCredentials();
  if (tls.cert_file.empty() && tls.key_file.empty()) {
    return absl::InvalidArgumentError("--tls-client-ca needs --tls-cert and --tls-key");
  }
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  RADSEARCH_RETURN_IF_ERROR(
      ReadPair(tls.cert_file, tls.key_file, &pair.cert_chain, &pair.private_key));
  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back(std::move(pair));
  if (!tls.client_ca_file.empty()) {
    absl::StatusOr<std::string> roots = ReadPem(tls.client_ca_file, "--tls-client-ca");
    if (!roots.ok()) return roots.status();
    options.pem_root_certs = *std::move(roots);
    options.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(options);
}

namespace {

// Adds "authorization: Bearer TOKEN" to every call of a channel. An interceptor rather than
// call credentials, which gRPC sends over TLS only: a server on loopback takes tokens in
// plaintext too.
class BearerTokenInterceptor : public grpc::experimental::Interceptor {
 public:
  explicit BearerTokenInterceptor(const std::string* header) : header_(header) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->insert({"authorization", *header_});
    }
    methods->Proceed();
  }

 private:
  const std::string* header_;
};

class BearerTokenFactory : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenFactory(std::string token) : header_("Bearer " + std::move(token)) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo*) override {
    return new BearerTokenInterceptor(&header_);
  }

 private:
  const std::string header_;  // Lives as long as the channel, which owns the factory.
};

absl::StatusOr<std::string> ReadToken(const std::string& path) {
  absl::StatusOr<std::string> text = nn::ReadFile(path);
  if (!text.ok()) {
    return absl::Status(text.status().code(),
                        absl::StrCat("--token-file: ", text.status().message()));
  }
  const std::string token(absl::StripAsciiWhitespace(*text));
  if (token.empty()) {
    return absl::FailedPreconditionError(absl::StrCat("--token-file: ", path, " is empty"));
  }
  return token;
}

}  // namespace

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeClientChannel(const std::string& address,
                                                                 const ClientCredentials& tls) {
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  grpc::ChannelArguments args;
  if (tls.enabled()) {
    grpc::SslCredentialsOptions options;
    RADSEARCH_RETURN_IF_ERROR(
        ReadPair(tls.cert_file, tls.key_file, &options.pem_cert_chain, &options.pem_private_key));
    if (!tls.ca_file.empty()) {
      absl::StatusOr<std::string> roots = ReadPem(tls.ca_file, "--tls-ca");
      if (!roots.ok()) return roots.status();
      options.pem_root_certs = *std::move(roots);
    }
    if (!tls.server_name.empty()) args.SetSslTargetNameOverride(tls.server_name);
    credentials = grpc::SslCredentials(options);
  }
  if (tls.token_file.empty()) return grpc::CreateCustomChannel(address, credentials, args);
  absl::StatusOr<std::string> token = ReadToken(tls.token_file);
  if (!token.ok()) return token.status();
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> factories;
  factories.push_back(std::make_unique<BearerTokenFactory>(*std::move(token)));
  return grpc::experimental::CreateCustomChannelWithInterceptors(address, credentials, args,
                                                                 std::move(factories));
}

}  // namespace radsearch::server
