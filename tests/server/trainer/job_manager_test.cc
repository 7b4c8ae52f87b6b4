#include "server/trainer/job_manager.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "models/nn/binary_io.h"
#include "models/rl/double_dqn_trainer.h"
#include "models/sim/scenarios.h"
#include "server/common/proto_convert.h"
#include "tests/support/test_store.h"

namespace radsearch::trainer {
namespace {

// The operator that submits the tests' jobs.
const server::Identity kOps{"survey-ops", server::Role::kOperator};

class JobManagerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);
    store_dir_ = testing::ShippedStoreCopy(dir_.str() + "/store");
  }
  JobManager::Options Options() {
    JobManager::Options o;
    o.store_dir = store_dir_;
    o.recipe = testing::TinyRecipe();
    o.window_recipe = testing::TinyWindowRecipe();
    o.threads = 1;
    o.eval_searches = 5;
    return o;
  }
  static v1::FineTuneRequest Request(std::int64_t episodes = 40) {
    v1::FineTuneRequest r;
    *r.add_layouts() = server::AreaToProto(OneWallArea());
    r.set_episodes(episodes);
    return r;
  }
  // Waits until the job has ended (or 60 s passed) and returns it.
  static v1::Job WaitForEnd(const JobManager& m, const std::string& id) {
    std::int64_t rev = -1;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    v1::Job job;
    while (std::chrono::steady_clock::now() < deadline) {
      job = *m.WaitForChange(id, kOps, rev, std::chrono::milliseconds(200), &rev);
      if (server::JobEnded(job.state())) break;
    }
    return job;
  }
  testing::ScratchDir dir_;
  std::string store_dir_;
};

TEST_F(JobManagerTest, AJobRunsAndPublishes) {
  auto m = *JobManager::Create(Options());
  absl::StatusOr<v1::Job> job = m->Submit(Request(), kOps);
  ASSERT_TRUE(job.ok()) << job.status();
  EXPECT_EQ(job->job_id(), "job-000001");
  EXPECT_EQ(job->state(), v1::JOB_STATE_QUEUED);
  EXPECT_EQ(job->request().base_model(), kDefaultModelName);
  const v1::Job done = WaitForEnd(*m, job->job_id());
  ASSERT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.message();
  EXPECT_EQ(done.result_model(), kDefaultModelName);
  EXPECT_EQ(done.result_version(), 2);
  EXPECT_EQ(done.episodes_done(), 40);
  EXPECT_FALSE(done.evaluation_json().empty());
  absl::StatusOr<ModelVersion> v = ModelStore(store_dir_).Find(kDefaultModelName, 2);
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(v->metadata["layout_hashes"][0], OneWallArea().Hash());
  EXPECT_EQ(v->metadata["published_by"],
            nlohmann::json({{"name", "survey-ops"}, {"role", "operator"}}));
  EXPECT_EQ(done.owner(), "survey-ops");
  EXPECT_EQ(done.owner_role(), "operator");
  EXPECT_EQ(m->List(kOps).size(), 1u);
}

TEST_F(JobManagerTest, AJobIsSeenOnlyByItsOwnerAndAdmins) {
  auto m = *JobManager::Create(Options());
  const std::string id = m->Submit(Request(100000), kOps)->job_id();
  const server::Identity other{"other-ops", server::Role::kOperator};
  const server::Identity admin{"root", server::Role::kAdmin};
  // To another operator the job does not exist: not its layouts, not its state.
  const absl::Status get = m->Get(id, other).status();
  EXPECT_TRUE(absl::IsNotFound(get)) << get;
  EXPECT_EQ(get.message(), "no job '" + id + "'");
  EXPECT_TRUE(m->List(other).empty());
  std::int64_t rev = 0;
  EXPECT_TRUE(absl::IsNotFound(
      m->WaitForChange(id, other, -1, std::chrono::milliseconds(1), &rev).status()));
  EXPECT_TRUE(absl::IsNotFound(m->Cancel(id, other).status()));
  EXPECT_FALSE(server::JobEnded(m->Get(id, kOps)->state()));
  // An admin sees and cancels every job.
  EXPECT_EQ(m->List(admin).size(), 1u);
  EXPECT_EQ(m->Get(id, admin)->request().layouts_size(), 1);
  EXPECT_TRUE(m->Cancel(id, admin).ok());
  EXPECT_EQ(WaitForEnd(*m, id).state(), v1::JOB_STATE_CANCELLED);
}

TEST_F(JobManagerTest, BadRequestsAreRefused) {
  auto m = *JobManager::Create(Options());
  // Each refusal has its code and names what was wrong.
  auto refused = [&m](const v1::FineTuneRequest& r, absl::StatusCode code,
                      const std::string& says) {
    const absl::Status s = m->Submit(r, kOps).status();
    EXPECT_EQ(s.code(), code) << s;
    EXPECT_NE(s.message().find(says), std::string::npos) << s;
  };
  v1::FineTuneRequest r = Request();
  r.clear_layouts();
  refused(r, absl::StatusCode::kInvalidArgument, "layout");
  r = Request();
  r.mutable_layouts(0)->set_width(100);
  refused(r, absl::StatusCode::kInvalidArgument, "100");
  for (const std::int64_t episodes : {std::int64_t{-1}, rl::kMaxFineTuneEpisodes + 1}) {
    r = Request();
    r.set_episodes(episodes);
    refused(r, absl::StatusCode::kInvalidArgument,
            "episodes must be in 1..200000 (this trainer's --max-episodes; 0 = 6000, or 160 "
            "searches for a detector-window base), got " +
                std::to_string(episodes));
  }
  r = Request();
  r.set_base_version(-2);
  refused(r, absl::StatusCode::kInvalidArgument,
          "base_version must be >= 0 (0 = the newest), got -2");
  r = Request();
  r.set_base_model("nope");
  refused(r, absl::StatusCode::kNotFound, "nope");
  for (const char* name : {"bad/name", "-rf"}) {
    r = Request();
    r.set_output_model(name);
    refused(r, absl::StatusCode::kInvalidArgument,
            std::string("'") + name + "' is not a model name (" + kModelNameRule + ")");
  }
  EXPECT_TRUE(absl::IsNotFound(m->Get("job-999999", kOps).status()));
  EXPECT_TRUE(absl::IsNotFound(m->Cancel("job-999999", kOps).status()));
  EXPECT_TRUE(m->List(kOps).empty());
}

TEST_F(JobManagerTest, CancelQueuedAndRunningJobs) {
  auto m = *JobManager::Create(Options());
  const std::string running = m->Submit(Request(100000), kOps)->job_id();
  const std::string queued = m->Submit(Request(), kOps)->job_id();
  absl::StatusOr<v1::Job> c = m->Cancel(queued, kOps);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->state(), v1::JOB_STATE_CANCELLED);
  const absl::Status again = m->Cancel(queued, kOps).status();
  EXPECT_TRUE(absl::IsFailedPrecondition(again));
  EXPECT_EQ(again.message(), "job " + queued + " has already ended (cancelled)");
  // Let the long one start, then cancel it.
  std::int64_t rev = -1;
  for (int i = 0; i < 100; ++i) {
    if (m->WaitForChange(running, kOps, rev, std::chrono::milliseconds(100), &rev)
            ->episodes_done() > 0)
      break;
  }
  ASSERT_TRUE(m->Cancel(running, kOps).ok());
  const v1::Job done = WaitForEnd(*m, running);
  EXPECT_EQ(done.state(), v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(ModelStore(store_dir_).List().size(), 1u);  // Nothing published.
}

TEST_F(JobManagerTest, QueueLimit) {
  JobManager::Options o = Options();
  o.max_queued = 1;
  auto m = *JobManager::Create(o);
  ASSERT_TRUE(m->Submit(Request(100000), kOps).ok());
  // The first may already be running; fill the queue, then one more is refused.
  absl::Status last;
  for (int i = 0; i < 3 && last.ok(); ++i) last = m->Submit(Request(), kOps).status();
  EXPECT_TRUE(absl::IsResourceExhausted(last)) << last;
}

TEST_F(JobManagerTest, AStoppedTrainerResumesItsJobFromTheCheckpoint) {
  std::string id;
  std::int64_t stopped_at = 0;
  {
    auto m = *JobManager::Create(Options());
    id = m->Submit(Request(120), kOps)->job_id();
    std::int64_t rev = -1;
    for (int i = 0; i < 300; ++i) {
      stopped_at =
          m->WaitForChange(id, kOps, rev, std::chrono::milliseconds(100), &rev)->episodes_done();
      if (stopped_at >= 30) break;
    }
    ASSERT_GE(stopped_at, 30);
  }  // Destroyed mid-job: the job checkpoints and stays running in the journal.
  EXPECT_TRUE(std::filesystem::exists(store_dir_ + "/.jobs/" + id + "/train/checkpoint.bin"));
  EXPECT_EQ(ModelStore(store_dir_).List().size(), 1u);
  // A trainer killed outright has reported progress past its last checkpoint: the journal
  // says 119 episodes, the checkpoint fewer.
  const std::string journal = store_dir_ + "/.jobs/" + id + "/job.json";
  v1::Job killed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(*nn::ReadFile(journal), &killed).ok());
  killed.set_episodes_done(119);
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(killed, &json).ok());
  ASSERT_TRUE(nn::WriteFileAtomic(journal, json).ok());
  const std::int64_t checkpoint =
      *rl::FineTuneCheckpointEpisode(store_dir_ + "/.jobs/" + id + "/train");
  ASSERT_LT(checkpoint, 119);
  auto m = *JobManager::Create(Options());
  const v1::Job before = *m->Get(id, kOps);
  EXPECT_NE(before.message().find(absl::StrCat("resuming from the checkpoint at episode ",
                                               checkpoint, " after a restart")),
            std::string::npos)
      << before.message();
  EXPECT_EQ(before.episodes_done(), checkpoint);
  const v1::Job done = WaitForEnd(*m, id);
  ASSERT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.message();
  EXPECT_EQ(done.episodes_done(), 120);
  EXPECT_EQ(ModelStore(store_dir_).List().size(), 2u);
  // New jobs get new ids after a restart.
  EXPECT_EQ(m->Submit(Request(), kOps)->job_id(), "job-000002");
}

TEST_F(JobManagerTest, AFailedJobsMessageNamesNoServerFolder) {
  // A file where the first job's training folder goes: the job cannot train.
  const std::string train = store_dir_ + "/.jobs/job-000001/train";
  std::filesystem::create_directories(store_dir_ + "/.jobs/job-000001");
  ASSERT_TRUE(nn::WriteFileAtomic(train, "in the way").ok());
  auto m = *JobManager::Create(Options());
  const std::string id = m->Submit(Request(), kOps)->job_id();
  ASSERT_EQ(id, "job-000001");
  const v1::Job failed = WaitForEnd(*m, id);
  ASSERT_EQ(failed.state(), v1::JOB_STATE_FAILED) << failed.message();
  EXPECT_EQ(failed.message().find(store_dir_), std::string::npos) << failed.message();
  EXPECT_EQ(failed.message().find(dir_.str()), std::string::npos) << failed.message();
  EXPECT_NE(failed.message().find("<jobs>/job-000001/train"), std::string::npos)
      << failed.message();
}

TEST_F(JobManagerTest, AFailureThatCouldNotBeJournaledStaysAFailureAfterARestart) {
  std::string id;
  {
    JobManager::Options o = Options();
    // A disk that fills up as the job fails: that state cannot be written.
    o.write_file = [](const std::string& path, std::string_view bytes) {
      if (bytes.find("JOB_STATE_FAILED") != std::string_view::npos) {
        return absl::ResourceExhaustedError("No space left on device");
      }
      return nn::WriteFileAtomic(path, bytes);
    };
    auto m = *JobManager::Create(o);
    const std::string blocker = m->Submit(Request(100000), kOps)->job_id();
    v1::FineTuneRequest r = Request();
    r.set_base_version(1);
    id = m->Submit(r, kOps)->job_id();
    // The base goes from the store before the job runs, so the job fails.
    std::filesystem::rename(store_dir_ + "/" + kDefaultModelName + "/1", dir_.str() + "/gone");
    // The blocker may have failed already, if it had not read its base before it went.
    m->Cancel(blocker, kOps).IgnoreError();
    const v1::Job failed = WaitForEnd(*m, id);
    ASSERT_EQ(failed.state(), v1::JOB_STATE_FAILED) << failed.message();
  }
  EXPECT_TRUE(std::filesystem::exists(store_dir_ + "/.jobs/" + id + "/job.json.failed"));
  std::filesystem::rename(dir_.str() + "/gone", store_dir_ + "/" + kDefaultModelName + "/1");
  auto m = *JobManager::Create(Options());
  const v1::Job after = *m->Get(id, kOps);
  EXPECT_EQ(after.state(), v1::JOB_STATE_FAILED) << after.message();
  EXPECT_NE(after.message().find("could not be written"), std::string::npos) << after.message();
  // Journaled properly now; it is not run again and publishes nothing.
  EXPECT_TRUE(std::filesystem::exists(store_dir_ + "/.jobs/" + id + "/job.json"));
  EXPECT_FALSE(std::filesystem::exists(store_dir_ + "/.jobs/" + id + "/job.json.failed"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(m->Get(id, kOps)->state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(ModelStore(store_dir_).List().size(), 1u);
}

TEST_F(JobManagerTest, AStartRemovesWhatAnInterruptedPublishLeft) {
  const std::string leftover = store_dir_ + "/" + kDefaultModelName + "/.publishing-1-2";
  std::filesystem::create_directories(leftover);
  std::ofstream(leftover + "/model.rsqn") << "half a model";
  std::filesystem::last_write_time(
      leftover, std::filesystem::file_time_type::clock::now() - std::chrono::hours(1));
  auto m = *JobManager::Create(Options());
  EXPECT_FALSE(std::filesystem::exists(leftover));
  EXPECT_EQ(ModelStore(store_dir_).List().size(), 1u);
}

TEST_F(JobManagerTest, QuotasBoundWhatOneJobAndOneIdentityMayAsk) {
  JobManager::Options o = Options();
  o.max_layouts = 3;
  o.max_episodes = 1000;
  o.max_jobs_per_identity = 2;
  auto m = *JobManager::Create(o);
  v1::FineTuneRequest many = Request();
  for (int i = 0; i < 3; ++i) *many.add_layouts() = many.layouts(0);
  const absl::Status layouts = m->Submit(many, kOps).status();
  EXPECT_TRUE(absl::IsInvalidArgument(layouts));
  EXPECT_EQ(layouts.message(),
            "a job takes at most 3 layouts (this trainer's --max-layouts), got 4");
  const absl::Status episodes = m->Submit(Request(1001), kOps).status();
  EXPECT_TRUE(absl::IsInvalidArgument(episodes));
  EXPECT_NE(episodes.message().find("episodes must be in 1..1000"), std::string::npos) << episodes;
  ASSERT_TRUE(m->Submit(Request(1000), kOps).ok());
  ASSERT_TRUE(m->Submit(Request(1000), kOps).ok());
  const absl::Status third = m->Submit(Request(1000), kOps).status();
  EXPECT_TRUE(absl::IsResourceExhausted(third)) << third;
  EXPECT_NE(third.message().find("'survey-ops' has 2 jobs queued or running"), std::string::npos);
  // Another identity has its own quota.
  EXPECT_TRUE(m->Submit(Request(1000), {"other-ops", server::Role::kOperator}).ok());
}

TEST_F(JobManagerTest, ListJobsComesInPages) {
  JobManager::Options o = Options();
  o.max_jobs_per_identity = 100;
  auto m = *JobManager::Create(o);
  const std::string blocker = m->Submit(Request(100000), kOps)->job_id();
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(m->Submit(Request(), kOps).ok());
  std::vector<std::string> seen;
  std::string token;
  int pages = 0;
  do {
    absl::StatusOr<std::vector<v1::Job>> page = m->List(kOps, 3, token, &token);
    ASSERT_TRUE(page.ok()) << page.status();
    EXPECT_LE(page->size(), 3u);
    for (const v1::Job& j : *page) seen.push_back(j.job_id());
    ++pages;
  } while (!token.empty() && pages < 10);
  EXPECT_EQ(pages, 3);
  ASSERT_EQ(seen.size(), 7u);
  EXPECT_EQ(seen.front(), blocker);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_TRUE(absl::IsInvalidArgument(m->List(kOps, 5000, "", &token).status()));
  ASSERT_TRUE(m->Cancel(blocker, kOps).ok());
}

TEST_F(JobManagerTest, OnlyTheNewestEndedJobsAndTunedVersionsAreKept) {
  JobManager::Options o = Options();
  o.keep_ended_jobs = 2;
  o.keep_tagged_versions = 1;
  o.eval_searches = 1;
  std::vector<std::string> ids;
  {
    auto m = *JobManager::Create(o);
    for (int i = 0; i < 3; ++i) {
      ids.push_back(m->Submit(Request(5), kOps)->job_id());
      ASSERT_EQ(WaitForEnd(*m, ids.back()).state(), v1::JOB_STATE_SUCCEEDED);
    }
    EXPECT_TRUE(absl::IsNotFound(m->Get(ids[0], kOps).status()));
    EXPECT_EQ(m->List(kOps).size(), 2u);
  }
  EXPECT_FALSE(std::filesystem::exists(store_dir_ + "/.jobs/" + ids[0]));
  // Of the three tuned versions (2, 3, 4) the newest stays, and the general version 1.
  std::vector<int> versions;
  for (const ModelVersion& v : ModelStore(store_dir_).List()) versions.push_back(v.version);
  EXPECT_EQ(versions, std::vector<int>({1, 4}));
  // A restart keeps to the same bounds.
  auto m = *JobManager::Create(o);
  EXPECT_EQ(m->List(kOps).size(), 2u);
}

TEST_F(JobManagerTest, AJobThatHadPublishedIsNotRunTwice) {
  // A journal that says "running" for a job whose model is already in the store (the
  // trainer died between publishing and journaling).
  ASSERT_TRUE(ModelStore(store_dir_)
                  .Publish(kDefaultModelName, *LoadDefaultModel(), {{"job_id", "job-000007"}})
                  .ok());
  v1::Job job;
  job.set_job_id("job-000007");
  job.set_state(v1::JOB_STATE_RUNNING);
  job.set_owner(kOps.name);
  *job.mutable_request() = Request();
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(job, &json).ok());
  std::filesystem::create_directories(store_dir_ + "/.jobs/job-000007");
  ASSERT_TRUE(nn::WriteFileAtomic(store_dir_ + "/.jobs/job-000007/job.json", json).ok());
  auto m = *JobManager::Create(Options());
  const v1::Job recovered = *m->Get("job-000007", kOps);
  EXPECT_EQ(recovered.state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(recovered.result_version(), 2);
  EXPECT_EQ(ModelStore(store_dir_).List().size(), 2u);
  EXPECT_EQ(m->Submit(Request(), kOps)->job_id(), "job-000008");
}

TEST_F(JobManagerTest, AnUnreadableJournalEntryIsLeftAlone) {
  std::filesystem::create_directories(store_dir_ + "/.jobs/job-000003");
  ASSERT_TRUE(nn::WriteFileAtomic(store_dir_ + "/.jobs/job-000003/job.json", "{not json").ok());
  absl::StatusOr<std::unique_ptr<JobManager>> m = JobManager::Create(Options());
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE((*m)->List(kOps).empty());
}

}  // namespace
}  // namespace radsearch::trainer
