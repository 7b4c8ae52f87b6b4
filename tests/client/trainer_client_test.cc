#include "client/trainer_client.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <thread>

#include "models/sim/scenarios.h"
#include "server/common/proto_convert.h"
#include "server/trainer/trainer_server.h"
#include "tests/support/test_store.h"

namespace radsearch::client {
namespace {

// A trainer on 127.0.0.1 (port 0 unless given) with a fine-tune of a few seconds.
std::unique_ptr<trainer::TrainerServer> StartTrainer(const std::string& store, int port = 0) {
  spdlog::set_level(spdlog::level::warn);
  trainer::TrainerOptions o;
  o.listen = "127.0.0.1:" + std::to_string(port);
  o.jobs.store_dir = store;
  o.jobs.recipe = testing::TinyRecipe();
  o.jobs.window_recipe = testing::TinyWindowRecipe();
  o.jobs.threads = 1;
  o.jobs.eval_searches = 3;
  absl::StatusOr<std::unique_ptr<trainer::TrainerServer>> server =
      trainer::TrainerServer::Create(o);
  EXPECT_TRUE(server.ok()) << server.status();
  return server.ok() ? *std::move(server) : nullptr;
}

v1::FineTuneRequest OneWallFineTune(int episodes) {
  v1::FineTuneRequest r;
  *r.add_layouts() = server::AreaToProto(OneWallArea());
  r.set_episodes(episodes);
  r.set_output_model("tuned");
  return r;
}

TEST(TrainerClientTest, SubmitAndWatchToTheEnd) {
  testing::ScratchDir dir;
  auto server = StartTrainer(testing::ShippedStoreCopy(dir.str() + "/store"));
  TrainerClient c(MakeChannel("127.0.0.1:" + std::to_string(server->port())));
  absl::StatusOr<v1::Job> job = c.Submit(OneWallFineTune(20));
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

TEST(TrainerClientTest, AWatchOutlivesATrainerRestart) {
  testing::ScratchDir dir;
  const std::string store = testing::ShippedStoreCopy(dir.str() + "/store");
  std::unique_ptr<trainer::TrainerServer> server = StartTrainer(store);
  const int port = server->port();
  TrainerClient c(MakeChannel("127.0.0.1:" + std::to_string(port)));
  absl::StatusOr<v1::Job> job = c.Submit(OneWallFineTune(200));
  ASSERT_TRUE(job.ok()) << job.status();
  // Once the job runs, the trainer stops (checkpointing it) and starts again on the same
  // store and port, where the job resumes.
  std::thread restart;
  bool restarted = false;
  auto restart_once = [&](const v1::Job& j) {
    if (restarted || j.state() != v1::JOB_STATE_RUNNING || j.episodes_done() == 0) return;
    restarted = true;
    restart = std::thread([&] {
      server.reset();
      server = StartTrainer(store, port);
    });
  };
  absl::StatusOr<v1::Job> end = c.Watch(job->job_id(), restart_once);
  restart.join();
  ASSERT_TRUE(restarted);
  ASSERT_TRUE(end.ok()) << end.status();
  EXPECT_EQ(end->state(), v1::JOB_STATE_SUCCEEDED) << end->message();
  EXPECT_EQ(end->episodes_done(), 200);

  // Without reconnecting, the watch ends with the restart: the stopping trainer ends it at once
  // rather than hold its shutdown until the job is done.
  job = c.Submit(OneWallFineTune(200));
  ASSERT_TRUE(job.ok()) << job.status();
  restarted = false;
  end = c.Watch(job->job_id(), restart_once, /*reconnect_seconds=*/0);
  restart.join();
  ASSERT_TRUE(restarted);
  EXPECT_TRUE(absl::IsUnavailable(end.status())) << end.status();
  EXPECT_NE(end.status().message().find("shutting down"), std::string::npos) << end.status();
}

}  // namespace
}  // namespace radsearch::client
