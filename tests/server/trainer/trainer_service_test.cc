// The trainer over real gRPC on 127.0.0.1 (port 0).
#include "server/trainer/trainer_service.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "client/trainer_client.h"
#include "models/sim/scenarios.h"
#include "server/common/proto_convert.h"
#include "server/common/status_util.h"
#include "server/trainer/trainer_server.h"
#include "tests/support/captured_log.h"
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
  const std::string id = client_->Submit(Request(1000000))->job_id();
  ASSERT_TRUE(client_->Cancel(id).ok());
  absl::StatusOr<v1::Job> last = client_->Watch(id, {});
  ASSERT_TRUE(last.ok());
  EXPECT_EQ(last->state(), v1::JOB_STATE_CANCELLED);
}

}  // namespace
}  // namespace radsearch::trainer
