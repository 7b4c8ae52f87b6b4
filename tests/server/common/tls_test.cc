#include "server/common/tls.h"

#include <gtest/gtest.h>

#include <fstream>

#include "client/planner_client.h"
#include "server/common/grpc_server.h"
#include "tests/support/loopback.h"
#include "tests/support/scratch_dir.h"

namespace radsearch::server {
namespace {

// The test certificates of tests/data/tls (make-certs.sh): a CA, a server certificate for
// 127.0.0.1, ::1 and localhost and a client certificate signed by it, and another CA.
std::string Tls(const std::string& file) { return std::string(RADSEARCH_TLS_DIR) + "/" + file; }

ServerTls ServerCertificate() {
  ServerTls tls;
  tls.cert_file = Tls("server.pem");
  tls.key_file = Tls("server.key");
  return tls;
}

ClientCredentials TrustingTheTestCa() {
  ClientCredentials tls;
  tls.ca_file = Tls("ca.pem");
  return tls;
}

class TlsTest : public ::testing::Test {
 protected:
  void Serve(const ServerTls& tls) {
    GrpcServerOptions o;
    o.listen = "127.0.0.1:0";
    o.tls = tls;
    absl::StatusOr<std::unique_ptr<GrpcServer>> s = GrpcServer::Start(o);
    ASSERT_TRUE(s.ok()) << s.status();
    server_ = *std::move(s);
  }
  // The whole server's health as `tls` sees it: "NOT_SERVING" once connected, or the error.
  std::string HealthOver(const ClientCredentials& tls) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
        MakeClientChannel(testing::Loopback(server_->port()), tls);
    if (!channel.ok()) return channel.status().ToString();
    client::PlannerClient c(*channel, 5.0);
    absl::StatusOr<std::string> health = c.Health();
    return health.ok() ? *health : health.status().ToString();
  }
  std::unique_ptr<GrpcServer> server_;
};

TEST_F(TlsTest, EmptySettingsArePlaintext) {
  EXPECT_FALSE(ServerTls().enabled());
  EXPECT_EQ(ServerTls().Describe(), "plaintext");
  EXPECT_EQ(ServerCertificate().Describe(), "TLS");
  EXPECT_FALSE(ClientCredentials().enabled());
  ClientCredentials system_roots;
  system_roots.tls = true;
  EXPECT_TRUE(system_roots.enabled());
  Serve(ServerTls());
  EXPECT_EQ(HealthOver(ClientCredentials()), "NOT_SERVING");
}

TEST_F(TlsTest, ATlsServerAnswersAClientThatVerifiesIt) {
  Serve(ServerCertificate());
  EXPECT_EQ(HealthOver(TrustingTheTestCa()), "NOT_SERVING");
  // The certificate names localhost too.
  ClientCredentials by_name = TrustingTheTestCa();
  by_name.server_name = "localhost";
  EXPECT_EQ(HealthOver(by_name), "NOT_SERVING");
}

TEST_F(TlsTest, NoCallGoesThroughWithoutVerifyingTheServer) {
  Serve(ServerCertificate());
  // Plaintext against TLS.
  EXPECT_NE(HealthOver(ClientCredentials()).find("UNAVAILABLE"), std::string::npos);
  // A client that trusts another CA, or expects another name.
  ClientCredentials other_ca;
  other_ca.ca_file = Tls("other-ca.pem");
  EXPECT_NE(HealthOver(other_ca).find("UNAVAILABLE"), std::string::npos);
  ClientCredentials other_name = TrustingTheTestCa();
  other_name.server_name = "planner.example.org";
  EXPECT_NE(HealthOver(other_name).find("UNAVAILABLE"), std::string::npos);
}

TEST_F(TlsTest, ATlsClientDoesNotFallBackToPlaintext) {
  Serve(ServerTls());
  EXPECT_NE(HealthOver(TrustingTheTestCa()).find("UNAVAILABLE"), std::string::npos);
}

TEST_F(TlsTest, MutualTlsRequiresAClientCertificateTheServerVerifies) {
  ServerTls mutual = ServerCertificate();
  mutual.client_ca_file = Tls("ca.pem");
  EXPECT_EQ(mutual.Describe(), "TLS, client certificates required");
  Serve(mutual);
  EXPECT_NE(HealthOver(TrustingTheTestCa()).find("UNAVAILABLE"), std::string::npos);
  ClientCredentials with_certificate = TrustingTheTestCa();
  with_certificate.cert_file = Tls("client.pem");
  with_certificate.key_file = Tls("client.key");
  EXPECT_EQ(HealthOver(with_certificate), "NOT_SERVING");
}

TEST_F(TlsTest, BadSettingsAreErrorsThatNameTheFlagAndFile) {
  radsearch::testing::ScratchDir scratch;
  const std::string not_pem = scratch.str() + "/not.pem";
  std::ofstream(not_pem) << "hello\n";
  const std::string missing = scratch.str() + "/missing.pem";
  struct Case {
    ServerTls tls;
    absl::StatusCode code;
    std::string want;
  };
  const Case kCases[] = {
      {{Tls("server.pem"), "", ""}, absl::StatusCode::kInvalidArgument, "--tls-key"},
      {{"", Tls("server.key"), ""}, absl::StatusCode::kInvalidArgument, "--tls-cert"},
      {{"", "", Tls("ca.pem")}, absl::StatusCode::kInvalidArgument, "--tls-client-ca needs"},
      {{missing, Tls("server.key"), ""},
       absl::StatusCode::kNotFound,
       "--tls-cert: cannot read " + missing},
      {{Tls("server.pem"), not_pem, ""},
       absl::StatusCode::kFailedPrecondition,
       "--tls-key: " + not_pem + " holds no PEM block"},
      {{Tls("server.pem"), Tls("server.key"), missing},
       absl::StatusCode::kNotFound,
       "--tls-client-ca: cannot read"},
  };
  for (const Case& c : kCases) {
    GrpcServerOptions o;
    o.listen = "127.0.0.1:0";
    o.tls = c.tls;
    absl::StatusOr<std::unique_ptr<GrpcServer>> s = GrpcServer::Start(o);
    ASSERT_FALSE(s.ok()) << c.want;
    EXPECT_EQ(s.status().code(), c.code) << s.status();
    EXPECT_NE(s.status().message().find(c.want), std::string::npos) << s.status();
  }
  ClientCredentials half;
  half.cert_file = Tls("client.pem");
  EXPECT_TRUE(absl::IsInvalidArgument(MakeClientChannel("127.0.0.1:1", half).status()));
  ClientCredentials missing_ca;
  missing_ca.ca_file = missing;
  absl::Status s = MakeClientChannel("127.0.0.1:1", missing_ca).status();
  EXPECT_TRUE(absl::IsNotFound(s)) << s;
  EXPECT_NE(s.message().find("--tls-ca"), std::string::npos) << s;
}

TEST_F(TlsTest, ACertificateWithAnotherKeyDoesNotServe) {
  GrpcServerOptions o;
  o.listen = "127.0.0.1:0";
  o.tls.cert_file = Tls("server.pem");
  o.tls.key_file = Tls("client.key");
  absl::StatusOr<std::unique_ptr<GrpcServer>> s = GrpcServer::Start(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("certificate and key"), std::string::npos) << s.status();
}

}  // namespace
}  // namespace radsearch::server
