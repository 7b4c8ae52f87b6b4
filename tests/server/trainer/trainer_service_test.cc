// The trainer over real gRPC on 127.0.0.1 (port 0).
#include "server/trainer/trainer_service.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <fstream>

#include "absl/strings/str_cat.h"
#include "client/trainer_client.h"
#include "models/sim/scenarios.h"
#include "server/common/auth.h"
#include "server/common/proto_convert.h"
#include "server/common/status_util.h"
#include "server/trainer/trainer_server.h"
#include "tests/support/captured_log.h"
#include "tests/support/raw_call.h"
#include "tests/support/test_store.h"

namespace radsearch::trainer {
namespace {

class TrainerServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);
    server::RefillAnswerLogBudgets();  // Each test's refusals are logged from a full budget.
    TrainerOptions o;
    o.listen = "127.0.0.1:0";
    o.jobs.store_dir = testing::ShippedStoreCopy(dir_.str() + "/store");
    o.jobs.recipe = testing::TinyRecipe();
    o.jobs.window_recipe = testing::TinyWindowRecipe();
    o.jobs.threads = 1;
    o.jobs.eval_searches = 5;
    server_ = *TrainerServer::Create(o);
    client_ = std::make_unique<client::TrainerClient>(
        client::MakeChannel("127.0.0.1:" + std::to_string(server_->port())));
  }
  static v1::FineTuneRequest Request(std::int64_t episodes) {
    v1::FineTuneRequest r;
    *r.add_layouts() = server::AreaToProto(OneWallArea());
    r.set_episodes(episodes);
    return r;
  }
  testing::ScratchDir dir_;
  std::unique_ptr<TrainerServer> server_;
  std::unique_ptr<client::TrainerClient> client_;
};

// A trainer with an auth file: a detector and two operators, by token.
TEST(TrainerAuthTest, OnlyOperatorsSubmitAndEachSeesItsOwnJobs) {
  spdlog::set_level(spdlog::level::warn);
  testing::ScratchDir dir;
  const auto write = [&dir](const std::string& file, const std::string& text) {
    std::ofstream(dir.str() + "/" + file) << text;
    return dir.str() + "/" + file;
  };
  std::string identities;
  for (const char* who : {"rover", "ops-a", "ops-b"}) {
    write(std::string(who) + ".token", std::string("secret-of-") + who);
    if (!identities.empty()) identities += ",";
    identities += absl::StrCat(R"({"name": ")", who, R"(", "role": ")",
                               std::string(who) == "rover" ? "detector" : "operator",
                               R"(", "token_sha256": ")",
                               server::Sha256Hex(std::string("secret-of-") + who), R"("})");
  }
  TrainerOptions o;
  o.listen = "127.0.0.1:0";
  o.auth_file = write("auth.json", R"({"identities": [)" + identities + "]}");
  o.jobs.store_dir = testing::ShippedStoreCopy(dir.str() + "/store");
  o.jobs.recipe = testing::TinyRecipe();
  o.jobs.window_recipe = testing::TinyWindowRecipe();
  o.jobs.threads = 1;
  absl::StatusOr<std::unique_ptr<TrainerServer>> trainer = TrainerServer::Create(o);
  ASSERT_TRUE(trainer.ok()) << trainer.status();
  const auto as = [&](const std::string& who) {
    server::ClientCredentials c;
    c.token_file = dir.str() + "/" + who + ".token";
    return client::TrainerClient(
        *server::MakeClientChannel("127.0.0.1:" + std::to_string((*trainer)->port()), c));
  };
  v1::FineTuneRequest r;
  *r.add_layouts() = server::AreaToProto(Area::Empty(10, 10));
  r.set_episodes(1);
  r.set_output_model("mallory");
  // A detector cannot publish a model, nor look at jobs.
  const absl::Status poison = as("rover").Submit(r).status();
  EXPECT_TRUE(absl::IsPermissionDenied(poison)) << poison;
  EXPECT_EQ(poison.message(),
            "SubmitLayout needs the role operator or above; 'rover' is a detector");
  EXPECT_TRUE(absl::IsPermissionDenied(as("rover").List().status()));
  // Nor can a caller without a token.
  EXPECT_TRUE(absl::IsUnauthenticated(
      client::TrainerClient(client::MakeChannel("127.0.0.1:" + std::to_string((*trainer)->port())))
          .List()
          .status()));
  r.set_episodes(100000);
  absl::StatusOr<v1::Job> job = as("ops-a").Submit(r);
  ASSERT_TRUE(job.ok()) << job.status();
  EXPECT_EQ(job->owner(), "ops-a");
  // Another operator neither lists, sees, watches nor cancels it.
  EXPECT_EQ(as("ops-b").List()->jobs_size(), 0);
  EXPECT_TRUE(absl::IsNotFound(as("ops-b").Get(job->job_id()).status()));
  EXPECT_TRUE(absl::IsNotFound(as("ops-b").Cancel(job->job_id()).status()));
  EXPECT_TRUE(absl::IsNotFound(as("ops-b").Watch(job->job_id(), {}).status()));
  EXPECT_EQ(as("ops-a").List()->jobs_size(), 1);
  EXPECT_EQ(as("ops-a").Cancel(job->job_id())->job_id(), job->job_id());
}

TEST_F(TrainerServiceTest, BytesThatAreNotARequestAreInvalidArgument) {
  const auto channel = client::MakeChannel("127.0.0.1:" + std::to_string(server_->port()));
  for (const char* method : {"/radsearch.v1.Trainer/SubmitLayout", "/radsearch.v1.Trainer/GetJob",
                             "/radsearch.v1.Trainer/CancelJob", "/radsearch.v1.Trainer/ListJobs",
                             "/radsearch.v1.Trainer/WatchJob"}) {
    const grpc::Status s = testing::RawUnary(channel, method, testing::kNotAMessage);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << method;
    EXPECT_NE(s.error_message().find("is not a radsearch.v1."), std::string::npos)
        << method << ": " << s.error_message();
  }
  EXPECT_TRUE(client_->List().ok());
}

TEST_F(TrainerServiceTest, SubmitWatchGetList) {
  absl::StatusOr<v1::Job> job = client_->Submit(Request(40));
  ASSERT_TRUE(job.ok()) << job.status();
  std::vector<v1::JobState> seen;
  absl::StatusOr<v1::Job> last =
      client_->Watch(job->job_id(), [&seen](const v1::Job& j) { seen.push_back(j.state()); });
  ASSERT_TRUE(last.ok()) << last.status();
  EXPECT_EQ(last->state(), v1::JOB_STATE_SUCCEEDED) << last->message();
  EXPECT_EQ(last->result_version(), 2);
  EXPECT_GE(seen.size(), 2u);
  EXPECT_EQ(seen.back(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(client_->Get(job->job_id())->state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(client_->List()->jobs_size(), 1);
  // Watching an ended job returns at once with its final form.
  EXPECT_EQ(client_->Watch(job->job_id(), {})->state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(client_->Cancel(job->job_id()).status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(TrainerServiceTest, ErrorsHaveTheirStatus) {
  const testing::CapturedLog log;
  v1::FineTuneRequest r = Request(40);
  r.clear_layouts();
  EXPECT_TRUE(absl::IsInvalidArgument(client_->Submit(r).status()));
  r = Request(40);
  r.set_base_model("nope");
  EXPECT_TRUE(absl::IsNotFound(client_->Submit(r).status()));
  EXPECT_TRUE(absl::IsNotFound(client_->Get("job-404").status()));
  EXPECT_TRUE(absl::IsNotFound(client_->Cancel("job-404").status()));
  EXPECT_TRUE(absl::IsNotFound(client_->Watch("job-404", {}).status()));
  // Each refusal is in the trainer's log, with the call and the client.
  for (const char* call : {"SubmitLayout", "GetJob", "CancelJob", "WatchJob"}) {
    EXPECT_NE(log.text().find(std::string("[info] ") + call + " from ipv4:127.0.0.1:"),
              std::string::npos)
        << call << "\n"
        << log.text();
  }
  EXPECT_NE(log.text().find("refused: NOT_FOUND: no job 'job-404'"), std::string::npos)
      << log.text();
}

TEST_F(TrainerServiceTest, CancelARunningJob) {
  const std::string id = client_->Submit(Request(200000))->job_id();
  ASSERT_TRUE(client_->Cancel(id).ok());
  absl::StatusOr<v1::Job> last = client_->Watch(id, {});
  ASSERT_TRUE(last.ok());
  EXPECT_EQ(last->state(), v1::JOB_STATE_CANCELLED);
}

}  // namespace
}  // namespace radsearch::trainer
