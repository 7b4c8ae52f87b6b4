#include "client/cli/job_output.h"

#include <gtest/gtest.h>

namespace radsearch::client {
namespace {

TEST(JobOutputTest, BarFillsItsShareAndClamps) {
  EXPECT_EQ(Bar(0.0, 4), "[....]");
  EXPECT_EQ(Bar(0.5, 4), "[##..]");
  EXPECT_EQ(Bar(1.0, 4), "[####]");
  EXPECT_EQ(Bar(-1.0, 4), "[....]");
  EXPECT_EQ(Bar(7.0, 4), "[####]");
}

TEST(JobOutputTest, JobJsonHoldsTheResultOnlyOnceThereIsOne) {
  v1::Job job;
  job.set_job_id("j1");
  job.set_state(v1::JOB_STATE_RUNNING);
  job.set_episodes_done(5);
  job.set_episodes_total(20);
  job.mutable_request()->set_base_model("dqn-10x10");
  nlohmann::json j = JobJson(job);
  EXPECT_EQ(j["job_id"], "j1");
  EXPECT_EQ(j["episodes_done"], 5);
  EXPECT_EQ(j["episodes_total"], 20);
  EXPECT_EQ(j["base_model"], "dqn-10x10");
  EXPECT_FALSE(j.contains("result_model"));
  EXPECT_FALSE(j.contains("evaluation"));
  job.set_result_model("dqn-10x10");
  job.set_result_version(3);
  job.set_evaluation_json(R"({"tuned": 1.0})");
  j = JobJson(job);
  EXPECT_EQ(j["result_version"], 3);
  EXPECT_EQ(j["evaluation"]["tuned"], 1.0);
}

}  // namespace
}  // namespace radsearch::client
