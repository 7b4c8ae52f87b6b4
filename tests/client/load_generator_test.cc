#include "client/load_generator.h"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <thread>

#include "client/planner_client.h"
#include "server/planner/planner_server.h"
#include "tests/support/loopback.h"

namespace radsearch::client {
namespace {

class LoadGeneratorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = testing::StartPlanner();
    channel_ = MakeChannel(testing::Loopback(server_->port()));
  }
  std::unique_ptr<planner::PlannerServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
};

TEST_F(LoadGeneratorTest, ManySessionsSearchAndAreMeasured) {
  LoadOptions o;
  o.sessions = 8;
  o.seconds = 0.5;
  o.warmup_seconds = 0.1;
  absl::StatusOr<LoadReport> r = RunLoad(channel_, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->errors, 0) << r->first_error;
  EXPECT_GT(r->observations, 0);
  EXPECT_GT(r->searches, 0);
  EXPECT_GT(r->p50_us, 0.0);
  EXPECT_LE(r->p50_us, r->p99_us);
  EXPECT_LE(r->p99_us, r->max_us);
  EXPECT_NEAR(r->observations_per_second * r->seconds, static_cast<double>(r->observations), 1.0);
  // Every search was ended: nothing is left on the server.
  EXPECT_EQ(server_->sessions().live_sessions(), 0);
}

// Sessions that dwell between measurements, as detectors do: each measures at most once per
// dwell.
TEST_F(LoadGeneratorTest, ADwellPacesEachSession) {
  LoadOptions o;
  o.sessions = 4;
  o.seconds = 1.0;
  o.warmup_seconds = 0.1;
  o.dwell_seconds = 0.25;
  absl::StatusOr<LoadReport> r = RunLoad(channel_, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->errors, 0) << r->first_error;
  EXPECT_GT(r->observations, 4);
  // Within the measured second each session waits out 0.25 s before every measurement but
  // the first of a search: at most 4 + 1 each.
  EXPECT_LE(r->observations, 4 * 5);
  EXPECT_EQ(server_->sessions().live_sessions(), 0);
  o.dwell_seconds = -1.0;
  EXPECT_TRUE(absl::IsInvalidArgument(RunLoad(channel_, o).status()));
}

// A planner that goes away mid-run: each session waits a little after a failed call instead
// of calling again at once, and the report names the error's code.
TEST_F(LoadGeneratorTest, APlannerThatStopsIsNotHammered) {
  LoadOptions o;
  o.sessions = 4;
  o.seconds = 1.0;
  o.warmup_seconds = 0.1;
  std::thread stop([this] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    server_.reset();
  });
  absl::StatusOr<LoadReport> r = RunLoad(channel_, o);
  stop.join();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_GT(r->observations, 0);
  EXPECT_GT(r->errors, 0);
  // At most one failure per session every kRetryPause, and a call cut off by the stop each.
  const double runtime = o.warmup_seconds + o.seconds + 0.5;  // With the wind-down.
  EXPECT_LE(r->errors, o.sessions * (2 + static_cast<int>(runtime / kRetryPauseSeconds)))
      << r->first_error;
  const bool named =
      r->first_error.rfind("UNAVAILABLE: ", 0) == 0 || r->first_error.rfind("CANCELLED: ", 0) == 0;
  EXPECT_TRUE(named) << r->first_error;
}

TEST_F(LoadGeneratorTest, BadOptionsAndAnUnknownPolicyAreErrors) {
  LoadOptions o;
  o.sessions = 0;
  EXPECT_TRUE(absl::IsInvalidArgument(RunLoad(channel_, o).status()));
  o.sessions = 2;
  o.seconds = 0;
  EXPECT_TRUE(absl::IsInvalidArgument(RunLoad(channel_, o).status()));
  o.seconds = 0.2;
  o.policy = "teleport";
  EXPECT_TRUE(absl::IsNotFound(RunLoad(channel_, o).status()));
}

// A source the simulated detectors cannot measure is an error before any search, not a run
// that reports no observations and no errors.
TEST_F(LoadGeneratorTest, AnUnusableSourceIsAnError) {
  LoadOptions o;
  o.sessions = 2;
  o.seconds = 0.2;
  o.warmup_seconds = 0.0;
  for (double intensity : {-5.0, std::numeric_limits<double>::infinity()}) {
    o.intensity_cps = intensity;
    const absl::Status s = RunLoad(channel_, o).status();
    EXPECT_TRUE(absl::IsInvalidArgument(s)) << intensity << ": " << s;
    EXPECT_NE(s.message().find("intensity"), std::string::npos) << s;
  }
  EXPECT_EQ(server_->sessions().live_sessions(), 0);
}

}  // namespace
}  // namespace radsearch::client
