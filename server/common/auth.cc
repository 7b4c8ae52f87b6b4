#include "server/common/auth.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "models/nn/binary_io.h"

namespace radsearch::server {
namespace {

using Digest = std::array<unsigned char, 32>;

Digest Sha256(std::string_view text) {
  Digest d{};
  unsigned int n = 0;
  EVP_Digest(text.data(), text.size(), d.data(), &n, EVP_sha256(), nullptr);
  return d;
}

std::optional<Digest> ParseDigest(std::string_view hex) {
  if (hex.size() != 64) return std::nullopt;
  Digest d{};
  for (size_t i = 0; i < d.size(); ++i) {
    int v = 0;
    for (char c : hex.substr(2 * i, 2)) {
      const char l = absl::ascii_tolower(c);
      if (l >= '0' && l <= '9') {
        v = v * 16 + (l - '0');
      } else if (l >= 'a' && l <= 'f') {
        v = v * 16 + (l - 'a' + 10);
      } else {
        return std::nullopt;
      }
    }
    d[i] = static_cast<unsigned char>(v);
  }
  return d;
}

constexpr std::string_view kBearer = "Bearer ";

bool HasPrefix(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

// The token of an "authorization: Bearer TOKEN" header; nullopt without one, "" for a header
// of another scheme (refused: the client meant to authenticate).
std::optional<std::string> BearerToken(const grpc::ServerContextBase& ctx) {
  const auto& md = ctx.client_metadata();
  auto it = md.find("authorization");
  if (it == md.end()) return std::nullopt;
  std::string_view value(it->second.data(), it->second.size());
  if (!HasPrefix(value, kBearer)) return std::string();
  return std::string(value.substr(kBearer.size()));
}

// The names the verified client certificate carries: common name, then subject alternative
// names.
std::vector<std::string> CertificateNames(const grpc::ServerContextBase& ctx) {
  std::vector<std::string> names;
  std::shared_ptr<const grpc::AuthContext> auth = ctx.auth_context();
  if (auth == nullptr || !auth->IsPeerAuthenticated()) return names;
  for (const char* property : {"x509_common_name", "x509_subject_alternative_name"}) {
    for (const grpc::string_ref& v : auth->FindPropertyValues(property)) {
      names.emplace_back(v.data(), v.size());
    }
  }
  return names;
}

}  // namespace

std::string Sha256Hex(std::string_view text) {
  const Digest d = Sha256(text);
  return absl::BytesToHexString(
      absl::string_view(reinterpret_cast<const char*>(d.data()), d.size()));
}

absl::StatusOr<Authenticator> Authenticator::FromFile(const std::string& path) {
  absl::StatusOr<std::string> text = nn::ReadFile(path);
  if (!text.ok()) {
    return absl::Status(text.status().code(),
                        absl::StrCat("--auth-file: ", text.status().message()));
  }
  absl::StatusOr<Authenticator> auth = FromJson(*text);
  if (!auth.ok()) {
    return absl::Status(auth.status().code(),
                        absl::StrCat("--auth-file ", path, ": ", auth.status().message()));
  }
  return auth;
}

absl::StatusOr<Authenticator> Authenticator::FromJson(std::string_view text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return absl::InvalidArgumentError("not a JSON object");
  }
  if (!j.contains("identities") || !j["identities"].is_array()) {
    return absl::InvalidArgumentError("needs an \"identities\" array");
  }
  Authenticator auth;
  auth.configured_ = true;
  std::set<std::string> names;
  std::set<std::string> certificates;
  int index = 0;
  for (const nlohmann::json& e : j["identities"]) {
    const std::string where = absl::StrCat("identities[", index++, "]");
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string() ||
        e["name"].get<std::string>().empty()) {
      return absl::InvalidArgumentError(absl::StrCat(where, " needs a non-empty \"name\""));
    }
    Entry entry;
    entry.identity.name = e["name"].get<std::string>();
    if (!names.insert(entry.identity.name).second) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": the name '", entry.identity.name, "' is used twice"));
    }
    if (!e.contains("role") || !e["role"].is_string()) {
      return absl::InvalidArgumentError(absl::StrCat(where, " needs a \"role\""));
    }
    absl::StatusOr<Role> role = ParseRole(e["role"].get<std::string>());
    if (!role.ok())
      return absl::InvalidArgumentError(absl::StrCat(where, ": ", role.status().message()));
    entry.identity.role = *role;
    if (e.contains("token_sha256")) {
      entry.token_sha256 = e["token_sha256"].is_string()
                               ? ParseDigest(e["token_sha256"].get<std::string>())
                               : std::nullopt;
      if (!entry.token_sha256) {
        return absl::InvalidArgumentError(absl::StrCat(
            where, ": \"token_sha256\" must be 64 hex digits (printf %s TOKEN | sha256sum)"));
      }
    }
    if (e.contains("certificate")) {
      if (!e["certificate"].is_string() || e["certificate"].get<std::string>().empty()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": \"certificate\" must be a non-empty name"));
      }
      entry.certificate = e["certificate"].get<std::string>();
      if (!certificates.insert(entry.certificate).second) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": the certificate name '", entry.certificate, "' is used twice"));
      }
    }
    if (!entry.token_sha256 && entry.certificate.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " needs \"token_sha256\" or \"certificate\""));
    }
    auth.entries_.push_back(std::move(entry));
  }
  if (j.contains("anonymous")) {
    if (!j["anonymous"].is_string()) {
      return absl::InvalidArgumentError("\"anonymous\" must be a role name");
    }
    absl::StatusOr<Role> role = ParseRole(j["anonymous"].get<std::string>());
    if (!role.ok())
      return absl::InvalidArgumentError(absl::StrCat("anonymous: ", role.status().message()));
    auth.anonymous_ = *role;
  }
  return auth;
}

absl::StatusOr<Identity> Authenticator::Authenticate(const grpc::ServerContextBase& ctx) const {
  const std::vector<std::string> cert_names = CertificateNames(ctx);
  if (!configured_) {
    return Identity{cert_names.empty() ? "anonymous" : cert_names.front(), Role::kAdmin};
  }
  if (std::optional<std::string> token = BearerToken(ctx)) {
    const Digest presented = Sha256(*token);
    const Entry* match = nullptr;
    for (const Entry& e : entries_) {  // Every digest is compared: no early exit.
      if (e.token_sha256 &&
          CRYPTO_memcmp(e.token_sha256->data(), presented.data(), presented.size()) == 0) {
        match = &e;
      }
    }
    if (match == nullptr) {
      return absl::UnauthenticatedError(
          "the bearer token matches no identity of this server (an \"authorization: Bearer "
          "TOKEN\" header)");
    }
    return match->identity;
  }
  if (!cert_names.empty()) {
    for (const Entry& e : entries_) {
      for (const std::string& n : cert_names) {
        if (!e.certificate.empty() && e.certificate == n) return e.identity;
      }
    }
    if (!anonymous_) {
      return absl::UnauthenticatedError(
          "the client certificate names no identity of this server; present a bearer token "
          "or a certificate the auth file lists");
    }
  }
  if (anonymous_) return Identity{"anonymous", *anonymous_};
  return absl::UnauthenticatedError(
      "this server needs a credential: a bearer token (radsearch --token-file) or a client "
      "certificate it knows");
}

bool Authenticator::uses_certificates() const {
  for (const Entry& e : entries_) {
    if (!e.certificate.empty()) return true;
  }
  return false;
}

std::string Authenticator::Describe() const {
  if (!configured_) return "open: no --auth-file, every caller is an admin";
  int tokens = 0;
  int certs = 0;
  for (const Entry& e : entries_) {
    tokens += e.token_sha256 ? 1 : 0;
    certs += e.certificate.empty() ? 0 : 1;
  }
  return absl::StrCat(
      entries_.size(), " identities (", tokens, " with tokens, ", certs,
      " with certificates), anonymous callers: ", anonymous_ ? RoleName(*anonymous_) : "refused");
}

absl::StatusOr<Authenticator> LoadAuthenticator(const std::string& auth_file,
                                                const ServerTls& tls) {
  if (auth_file.empty()) return Authenticator();
  absl::StatusOr<Authenticator> auth = Authenticator::FromFile(auth_file);
  if (auth.ok() && auth->uses_certificates() && tls.client_ca_file.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--auth-file ", auth_file,
        " names client certificates, but without --tls-client-ca no client presents one"));
  }
  return auth;
}

absl::StatusOr<Identity> Authorize(const Authenticator& auth, const grpc::ServerContextBase& ctx,
                                   Role needed, std::string_view call) {
  absl::StatusOr<Identity> who = auth.Authenticate(ctx);
  if (!who.ok()) return who.status();
  if (absl::Status s = Require(*who, needed, call); !s.ok()) return s;
  return who;
}

bool IsLoopbackAddress(std::string_view listen) {
  if (HasPrefix(listen, "unix:")) return true;
  std::string_view host = listen;
  if (HasPrefix(host, "[")) {
    const size_t end = host.find(']');
    host = end == std::string_view::npos ? host.substr(1) : host.substr(1, end - 1);
  } else if (const size_t colon = host.rfind(':'); colon != std::string_view::npos) {
    host = host.substr(0, colon);
  }
  return host == "localhost" || host == "::1" || HasPrefix(host, "127.");
}

void WarnAboutExposure(std::string_view server_name, std::string_view listen,
                       const Authenticator& auth, bool tls) {
  if (IsLoopbackAddress(listen)) return;
  if (auth.open()) {
    spdlog::warn(
        "the {} listens on {} with NO AUTHENTICATION: anyone who reaches it is an admin, can "
        "end any search it learns the id of, submit and cancel every fine-tune and publish "
        "models. Give it --auth-file (docs/security.md), or listen on 127.0.0.1.",
        server_name, listen);
  } else if (!tls) {
    spdlog::warn(
        "the {} listens on {} in plaintext: bearer tokens cross the network readable. Give it "
        "--tls-cert and --tls-key (docs/security.md).",
        server_name, listen);
  }
}

}  // namespace radsearch::server
