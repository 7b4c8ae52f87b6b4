#include "server/common/auth.h"

#include <gtest/gtest.h>

#include <fstream>

#include "client/planner_client.h"
#include "tests/support/captured_log.h"
#include "tests/support/loopback.h"
#include "tests/support/scratch_dir.h"

namespace radsearch::server {
namespace {

std::string Tls(const std::string& file) { return std::string(RADSEARCH_TLS_DIR) + "/" + file; }

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(AuthTest, Sha256HexIsTheStandardDigest) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(AuthTest, RolesParseByName) {
  EXPECT_EQ(*ParseRole("operator"), Role::kOperator);
  EXPECT_EQ(RoleName(Role::kAdmin), std::string("admin"));
  EXPECT_TRUE(absl::IsInvalidArgument(ParseRole("root").status()));
}

TEST(AuthTest, RequireRefusesALowerRole) {
  const Identity rover{"rover-7", Role::kDetector};
  EXPECT_TRUE(Require(rover, Role::kDetector, "Observe").ok());
  const absl::Status s = Require(rover, Role::kOperator, "SubmitLayout");
  EXPECT_TRUE(absl::IsPermissionDenied(s));
  EXPECT_EQ(s.message(), "SubmitLayout needs the role operator or above; 'rover-7' is a detector");
  EXPECT_TRUE(Require({"root", Role::kAdmin}, Role::kOperator, "CancelJob").ok());
}

struct BadFile {
  std::string json;
  std::string message;  // A part of the refusal.
};

TEST(AuthTest, BadAuthFilesAreRefusedNamingTheEntry) {
  const std::string digest(64, 'a');
  const std::vector<BadFile> cases = {
      {"not json", "not a JSON object"},
      {"{}", "needs an \"identities\" array"},
      {R"({"identities": [{"role": "detector", "token_sha256": ")" + digest + R"("}]})",
       "identities[0] needs a non-empty \"name\""},
      {R"({"identities": [{"name": "a", "role": "root", "token_sha256": ")" + digest + R"("}]})",
       "identities[0]: unknown role 'root'"},
      {R"({"identities": [{"name": "a", "role": "admin", "token_sha256": "abc"}]})",
       "\"token_sha256\" must be 64 hex digits"},
      {R"({"identities": [{"name": "a", "role": "admin"}]})",
       "identities[0] needs \"token_sha256\" or \"certificate\""},
      {R"({"identities": [{"name": "a", "role": "admin", "certificate": "x"},
                          {"name": "a", "role": "admin", "certificate": "y"}]})",
       "identities[1]: the name 'a' is used twice"},
      {R"({"identities": [{"name": "a", "role": "admin", "certificate": "x"},
                          {"name": "b", "role": "admin", "certificate": "x"}]})",
       "the certificate name 'x' is used twice"},
      {R"({"identities": [], "anonymous": "everyone"})", "anonymous: unknown role"},
  };
  for (const BadFile& c : cases) {
    absl::StatusOr<Authenticator> a = Authenticator::FromJson(c.json);
    ASSERT_FALSE(a.ok()) << c.json;
    EXPECT_TRUE(absl::IsInvalidArgument(a.status())) << a.status();
    EXPECT_NE(a.status().message().find(c.message), std::string::npos) << a.status();
  }
  EXPECT_TRUE(absl::IsNotFound(Authenticator::FromFile("/nonexistent/auth.json").status()));
}

TEST(AuthTest, ADescriptionCountsTheIdentitiesAndNamesNoSecret) {
  EXPECT_EQ(Authenticator().Describe(), "open: no --auth-file, every caller is an admin");
  absl::StatusOr<Authenticator> a = Authenticator::FromJson(
      R"({"identities": [{"name": "a", "role": "admin", "token_sha256": ")" + Sha256Hex("t") +
      R"("}, {"name": "b", "role": "operator", "certificate": "b.example"}],
          "anonymous": "detector"})");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->Describe(),
            "2 identities (1 with tokens, 1 with certificates), anonymous callers: detector");
  EXPECT_TRUE(a->uses_certificates());
  EXPECT_FALSE(a->open());
}

TEST(AuthTest, CertificateIdentitiesNeedClientCertificates) {
  testing::ScratchDir dir;
  Write(dir.str() + "/auth.json",
        R"({"identities": [{"name": "b", "role": "operator", "certificate": "b.example"}]})");
  const absl::Status s = LoadAuthenticator(dir.str() + "/auth.json", ServerTls()).status();
  EXPECT_TRUE(absl::IsInvalidArgument(s));
  EXPECT_NE(s.message().find("without --tls-client-ca no client presents one"), std::string::npos);
  EXPECT_TRUE(LoadAuthenticator("", ServerTls())->open());
}

TEST(AuthTest, LoopbackAddresses) {
  for (const char* a : {"127.0.0.1:50051", "127.1.2.3:0", "localhost:7", "[::1]:0", "unix:/tmp/s"})
    EXPECT_TRUE(IsLoopbackAddress(a)) << a;
  for (const char* a : {"0.0.0.0:50051", "[::]:0", "10.0.0.5:1", "planner.example:443"})
    EXPECT_FALSE(IsLoopbackAddress(a)) << a;
}

TEST(AuthTest, AnOpenServerBeyondLoopbackSaysSoAtStart) {
  const testing::CapturedLog log;
  WarnAboutExposure("planner", "127.0.0.1:50051", Authenticator(), false);
  EXPECT_EQ(log.text(), "");
  WarnAboutExposure("planner", "0.0.0.0:50051", Authenticator(), false);
  EXPECT_NE(log.text().find("[warning] the planner listens on 0.0.0.0:50051 with NO "
                            "AUTHENTICATION"),
            std::string::npos)
      << log.text();
  absl::StatusOr<Authenticator> tokens = Authenticator::FromJson(
      R"({"identities": [{"name": "a", "role": "admin", "token_sha256": ")" + Sha256Hex("t") +
      R"("}]})");
  WarnAboutExposure("trainer", "[::]:50052", *tokens, false);
  EXPECT_NE(log.text().find("the trainer listens on [::]:50052 in plaintext: bearer tokens cross "
                            "the network readable"),
            std::string::npos)
      << log.text();
}

// A planner with an auth file: two detectors by token, an operator by client certificate.
class AuthenticatedPlannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Write(Token("rover-7"), "token-of-rover-7\n");
    Write(Token("rover-8"), "token-of-rover-8");
    Write(Token("wrong"), "token-of-nobody");
  }
  // With mutual TLS, the test client certificate is the operator "ops".
  void Start(bool mutual_tls) {
    Write(
        dir_.str() + "/auth.json",
        R"({"identities": [
                {"name": "rover-7", "role": "detector", "token_sha256": ")" +
            Sha256Hex("token-of-rover-7") + R"("},
                {"name": "rover-8", "role": "detector", "token_sha256": ")" +
            Sha256Hex("token-of-rover-8") + R"("})" +
            (mutual_tls
                 ? R"(, {"name": "ops", "role": "operator", "certificate": "radsearch test client"})"
                 : "") +
            "]}");
    planner::PlannerOptions o;
    o.auth_file = dir_.str() + "/auth.json";
    if (mutual_tls) {
      o.tls.cert_file = Tls("server.pem");
      o.tls.key_file = Tls("server.key");
      o.tls.client_ca_file = Tls("ca.pem");
    }
    server_ = testing::StartPlanner(o);
    ASSERT_NE(server_, nullptr);
  }
  std::string Token(const std::string& who) const { return dir_.str() + "/" + who + ".token"; }
  client::PlannerClient As(ClientCredentials c) const {
    return client::PlannerClient(*MakeClientChannel(testing::Loopback(server_->port()), c), 10.0);
  }
  client::PlannerClient WithToken(const std::string& who) const {
    ClientCredentials c;
    c.token_file = Token(who);
    return As(c);
  }
  static v1::StartSearchRequest Request() {
    v1::StartSearchRequest r;
    r.mutable_area()->set_width(10);
    r.mutable_area()->set_height(10);
    r.set_policy("gradient");
    return r;
  }
  testing::ScratchDir dir_;
  std::unique_ptr<planner::PlannerServer> server_;
};

TEST_F(AuthenticatedPlannerTest, ACallWithoutAKnownCredentialIsUnauthenticated) {
  Start(false);
  client::PlannerClient nobody = As({});
  const absl::Status none = nobody.StartSearch(Request()).status();
  EXPECT_TRUE(absl::IsUnauthenticated(none)) << none;
  EXPECT_NE(none.message().find("this server needs a credential"), std::string::npos) << none;
  EXPECT_TRUE(absl::IsUnauthenticated(nobody.ListPolicies().status()));
  EXPECT_TRUE(absl::IsUnauthenticated(nobody.ListModels().status()));
  EXPECT_TRUE(absl::IsUnauthenticated(nobody.Observe("0123", {{0, 0}, 30.0, 1.0}).status()));
  const absl::Status wrong = WithToken("wrong").StartSearch(Request()).status();
  EXPECT_TRUE(absl::IsUnauthenticated(wrong)) << wrong;
  EXPECT_NE(wrong.message().find("the bearer token matches no identity"), std::string::npos);
  // Health stays open, for probes.
  EXPECT_EQ(*nobody.Health(), "SERVING");
  EXPECT_TRUE(WithToken("rover-7").ListPolicies().ok());
}

TEST_F(AuthenticatedPlannerTest, AnotherIdentityCannotSteerOrEndASession) {
  Start(false);
  client::PlannerClient owner = WithToken("rover-7");
  client::PlannerClient other = WithToken("rover-8");
  absl::StatusOr<v1::StartSearchResponse> started = owner.StartSearch(Request());
  ASSERT_TRUE(started.ok()) << started.status();
  const std::string id = started->session_id();
  EXPECT_EQ(id.size(), 32u);  // 128 bits.
  const Measurement first{{0, 0}, 30.0, 1.0};
  // Knowing the id is not enough: the answer is the one for an id that does not exist.
  const absl::Status observe = other.Observe(id, first).status();
  EXPECT_TRUE(absl::IsNotFound(observe)) << observe;
  EXPECT_EQ(observe.message(), "no live session '" + id + "'");
  EXPECT_TRUE(absl::IsNotFound(other.EndSearch(id, false).status()));
  // The owner's search goes on untouched.
  EXPECT_TRUE(owner.Observe(id, first).ok());
  const absl::Status ended = owner.EndSearch(id, false).status();
  EXPECT_TRUE(ended.ok()) << ended;
}

TEST_F(AuthenticatedPlannerTest, AClientCertificateIsAnIdentity) {
  Start(true);
  ClientCredentials ops;
  ops.ca_file = Tls("ca.pem");
  ops.cert_file = Tls("client.pem");
  ops.key_file = Tls("client.key");
  client::PlannerClient by_certificate = As(ops);
  absl::StatusOr<v1::StartSearchResponse> started = by_certificate.StartSearch(Request());
  ASSERT_TRUE(started.ok()) << started.status();
  // The same certificate with a detector's token is that detector, who does not own it.
  ops.token_file = Token("rover-7");
  EXPECT_TRUE(
      absl::IsNotFound(As(ops).Observe(started->session_id(), {{0, 0}, 30.0, 1.0}).status()));
  EXPECT_TRUE(by_certificate.Observe(started->session_id(), {{0, 0}, 30.0, 1.0}).ok());
}

}  // namespace
}  // namespace radsearch::server
