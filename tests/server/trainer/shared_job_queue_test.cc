#include "server/trainer/shared_job_queue.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <set>

#include "models/rl/fine_tune.h"
#include "models/sim/scenarios.h"
#include "models/store/model_store.h"
#include "server/common/proto_convert.h"
#include "tests/support/redis_server.h"
#include "tests/support/test_store.h"

namespace radsearch::trainer {
namespace {

const server::Identity kOps{"survey-ops", server::Role::kOperator};
const server::Identity kOther{"other-team", server::Role::kOperator};

class SharedJobQueueTest : public ::testing::Test {
 protected:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);
    ASSERT_TRUE(redis_.ready());
    client_ = redis_.Client();
    store_dir_ = testing::ShippedStoreCopy(dir_.str() + "/store");
  }
  std::unique_ptr<SharedJobQueue> Worker(const std::string& name, double lease = 10.0) {
    SharedJobQueue::Options o;
    o.jobs.store_dir = store_dir_;
    o.jobs.recipe = testing::TinyRecipe();
    o.jobs.window_recipe = testing::TinyWindowRecipe();
    o.jobs.threads = 1;
    o.jobs.eval_searches = 5;
    o.lease_seconds = lease;
    o.worker_name = name;
    o.watch_poll_seconds = 0.05;
    absl::StatusOr<std::unique_ptr<SharedJobQueue>> q = SharedJobQueue::Create(client_.get(), o);
    EXPECT_TRUE(q.ok()) << q.status();
    return q.ok() ? *std::move(q) : nullptr;
  }
  static v1::FineTuneRequest Request(std::int64_t episodes = 40) {
    v1::FineTuneRequest r;
    *r.add_layouts() = server::AreaToProto(OneWallArea());
    r.set_episodes(episodes);
    return r;
  }
  // Waits until `pred` holds for the job (or 60 s passed) and returns it.
  static v1::Job WaitUntil(const Jobs& jobs, const std::string& id,
                           const std::function<bool(const v1::Job&)>& pred) {
    std::int64_t rev = -1;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    v1::Job job;
    while (std::chrono::steady_clock::now() < deadline) {
      job = *jobs.WaitForChange(id, kOps, rev, std::chrono::milliseconds(200), &rev);
      if (pred(job)) break;
    }
    return job;
  }
  static v1::Job WaitForEnd(const Jobs& jobs, const std::string& id) {
    return WaitUntil(jobs, id, [](const v1::Job& j) { return server::JobEnded(j.state()); });
  }
  // How many versions of the store job `id` published.
  int Published(const std::string& id) const {
    int n = 0;
    for (const ModelVersion& v : ModelStore(store_dir_).List()) {
      n += v.metadata.value("job_id", "") == id ? 1 : 0;
    }
    return n;
  }
  testing::ScratchDir dir_;
  testing::RedisServer redis_;
  std::unique_ptr<server::RedisClient> client_;
  std::string store_dir_;
};

TEST_F(SharedJobQueueTest, WorkersShareTheQueueAndEveryJobPublishesOnce) {
  auto a = Worker("a");
  auto b = Worker("b");
  std::vector<std::string> ids;
  for (int i = 0; i < 4; ++i) {
    absl::StatusOr<v1::Job> job = (i % 2 == 0 ? a : b)->Submit(Request(), kOps);
    ASSERT_TRUE(job.ok()) << job.status();
    ids.push_back(job->job_id());
  }
  EXPECT_EQ(ids.front(), "job-000001");
  std::set<int> versions;
  for (const std::string& id : ids) {
    const v1::Job done = WaitForEnd(*b, id);
    ASSERT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.message();
    versions.insert(done.result_version());
    EXPECT_EQ(Published(id), 1) << id;
    // Either worker answers for it.
    EXPECT_EQ(a->Get(id, kOps)->result_version(), done.result_version());
  }
  EXPECT_EQ(versions.size(), 4u);
  EXPECT_EQ(a->List(kOps).size(), 4u);
  EXPECT_GT(a->episodes_trained() + b->episodes_trained(), 0);
  EXPECT_EQ(a->CountByState()[v1::JOB_STATE_SUCCEEDED], 4);
  EXPECT_TRUE(absl::IsNotFound(a->Get(ids[0], kOther).status()));
  EXPECT_TRUE(a->List(kOther).empty());
}

TEST_F(SharedJobQueueTest, ListsInPagesAndRefusesABadToken) {
  auto a = Worker("a");
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(a->Submit(Request(), kOps).ok());
  std::string token;
  absl::StatusOr<std::vector<v1::Job>> page = a->List(kOps, 2, "", &token);
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->size(), 2u);
  EXPECT_EQ(token, "job-000002");
  page = a->List(kOps, 2, token, &token);
  ASSERT_EQ(page->size(), 1u);
  EXPECT_EQ((*page)[0].job_id(), "job-000003");
  EXPECT_TRUE(token.empty());
  EXPECT_TRUE(absl::IsInvalidArgument(a->List(kOps, 2, "nope", &token).status()));
  EXPECT_TRUE(absl::IsInvalidArgument(a->List(kOps, 5000, "", &token).status()));
}

TEST_F(SharedJobQueueTest, QuotasHoldAcrossWorkers) {
  auto a = Worker("a");
  auto b = Worker("b");
  // Long jobs, so that they stay queued or running while the quota is tested.
  for (int i = 0; i < 4; ++i) ASSERT_TRUE((i % 2 ? a : b)->Submit(Request(100000), kOps).ok());
  absl::Status over = a->Submit(Request(), kOps).status();
  EXPECT_TRUE(absl::IsResourceExhausted(over)) << over;
  EXPECT_NE(over.message().find("has 4 jobs"), std::string::npos) << over;
  EXPECT_TRUE(b->Submit(Request(), kOther).ok());
  for (const v1::Job& j : a->List(kOps)) a->Cancel(j.job_id(), kOps).IgnoreError();
}

TEST_F(SharedJobQueueTest, AnyWorkerCancelsAQueuedOrRunningJob) {
  auto a = Worker("a");
  auto b = Worker("b");
  const std::string running = a->Submit(Request(100000), kOps)->job_id();
  const std::string queued = a->Submit(Request(100000), kOps)->job_id();
  const std::string third = a->Submit(Request(100000), kOps)->job_id();
  const v1::Job r = WaitUntil(*b, running, [](const v1::Job& j) {
    return j.state() == v1::JOB_STATE_RUNNING && j.episodes_done() > 0;
  });
  ASSERT_EQ(r.state(), v1::JOB_STATE_RUNNING);
  absl::StatusOr<v1::Job> c = b->Cancel(third, kOps);
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_TRUE(b->Cancel(running, kOps).ok());
  ASSERT_TRUE(a->Cancel(queued, kOps).ok());
  for (const std::string& id : {running, queued, third}) {
    EXPECT_EQ(WaitForEnd(*a, id).state(), v1::JOB_STATE_CANCELLED) << id;
    EXPECT_EQ(Published(id), 0);
  }
  EXPECT_TRUE(absl::IsFailedPrecondition(a->Cancel(running, kOps).status()));
  EXPECT_TRUE(absl::IsNotFound(a->Cancel(running, kOther).status()));
}

TEST_F(SharedJobQueueTest, AJobWhoseWorkerStoppedRenewingIsTakenOverAndFinished) {
  auto a = Worker("a");
  const std::string id = a->Submit(Request(), kOps)->job_id();
  a.reset();  // No worker is left to run it...
  // ...but a ghost that takes the job from the queue and then dies, never renewing its claim.
  absl::StatusOr<server::RedisReply> taken =
      client_->Command({"XREADGROUP", "GROUP", "trainers", "ghost", "COUNT", "1", "STREAMS",
                        "radsearch:jobs:queue", ">"});
  ASSERT_TRUE(taken.ok()) << taken.status();
  ASSERT_FALSE(taken->nil());
  auto b = Worker("b", /*lease=*/1.0);
  const v1::Job done = WaitForEnd(*b, id);
  ASSERT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.message();
  EXPECT_EQ(b->taken_over(), 1);
  EXPECT_EQ(Published(id), 1);
}

TEST_F(SharedJobQueueTest, AStoppingWorkerHandsItsJobBackAndAnotherResumesIt) {
  auto a = Worker("a");
  const std::string id = a->Submit(Request(400), kOps)->job_id();
  const v1::Job midway =
      WaitUntil(*a, id, [](const v1::Job& j) { return j.episodes_done() >= 50; });
  ASSERT_EQ(midway.state(), v1::JOB_STATE_RUNNING) << midway.message();
  a.reset();
  auto b = Worker("b");
  const v1::Job handed = *b->Get(id, kOps);
  EXPECT_NE(handed.message().find("handed back"), std::string::npos) << handed.message();
  const v1::Job done = WaitForEnd(*b, id);
  ASSERT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.message();
  EXPECT_EQ(done.episodes_done(), 400);
  EXPECT_LT(b->episodes_trained(), 400) << "b trained the episodes a had trained again";
  EXPECT_EQ(Published(id), 1);
}

}  // namespace
}  // namespace radsearch::trainer
