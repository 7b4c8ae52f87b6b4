#include "client/trainer_client.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "models/sim/scenarios.h"
#include "server/common/proto_convert.h"
#include "server/trainer/trainer_server.h"
#include "tests/support/test_store.h"

namespace radsearch::client {
namespace {

TEST(TrainerClientTest, StateNames) {
  EXPECT_EQ(JobStateName(v1::JOB_STATE_QUEUED), "queued");
  EXPECT_EQ(JobStateName(v1::JOB_STATE_SUCCEEDED), "succeeded");
  EXPECT_EQ(JobStateName(v1::JOB_STATE_CANCELLED), "cancelled");
}

TEST(TrainerClientTest, SubmitAndWatchToTheEnd) {
  spdlog::set_level(spdlog::level::warn);
  testing::ScratchDir dir;
  trainer::TrainerOptions o;
  o.listen = "127.0.0.1:0";
  o.jobs.store_dir = testing::ShippedStoreCopy(dir.str() + "/store");
  o.jobs.recipe = testing::TinyRecipe();
  o.jobs.threads = 1;
  o.jobs.eval_searches = 3;
  auto server = *trainer::TrainerServer::Create(o);
  TrainerClient c(MakeChannel("127.0.0.1:" + std::to_string(server->port())));
  v1::FineTuneRequest r;
  *r.add_layouts() = server::AreaToProto(OneWallArea());
  r.set_episodes(20);
  r.set_output_model("tuned");
  absl::StatusOr<v1::Job> job = c.Submit(r);
  ASSERT_TRUE(job.ok()) << job.status();
  std::int64_t last_done = -1;
  bool monotone = true;
  absl::StatusOr<v1::Job> end = c.Watch(job->job_id(), [&](const v1::Job& j) {
    monotone = monotone && j.episodes_done() >= last_done;
    last_done = j.episodes_done();
  });
  ASSERT_TRUE(end.ok()) << end.status();
  EXPECT_TRUE(monotone);
  EXPECT_EQ(end->state(), v1::JOB_STATE_SUCCEEDED) << end->message();
  EXPECT_EQ(end->result_model(), "tuned");
  EXPECT_EQ(end->result_version(), 1);
  EXPECT_EQ(c.List()->jobs_size(), 1);
}

}  // namespace
}  // namespace radsearch::client
