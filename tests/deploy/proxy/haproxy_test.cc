// The fleet on one machine, for real: one Redis, three planner processes sharing their
// searches through it (--redis) with haproxy and deploy/proxy/haproxy.cfg in front of them,
// and two trainer workers sharing one job queue through it on one model store. Concurrent
// simulated searches run through the proxy and fine-tune jobs through the trainers while one
// planner and one trainer are SIGKILLed.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include "client/call.h"
#include "client/planner_client.h"
#include "client/trainer_client.h"
#include "models/rl/fine_tune.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"
#include "models/store/model_store.h"
#include "server/common/proto_convert.h"
#include "tests/support/child_process.h"
#include "tests/support/loopback.h"
#include "tests/support/redis_server.h"
#include "tests/support/scratch_dir.h"
#include "tests/support/test_store.h"

namespace radsearch {
namespace {

using testing::ChildProcess;
using testing::Loopback;
using testing::WaitFor;

constexpr int kPlanners = 3;
constexpr int kSearches = 256;
constexpr int kTrainers = 2;
constexpr int kJobs = 4;
constexpr double kJobLeaseSeconds = 2.0;

// The searches: the paper's one-wall area, sources and starts drawn from the search's number.
EpisodeSpec Spec(int i) {
  const Area area = OneWallArea();
  EpisodeSpec spec;
  spec.seed = 1000 + i;
  spec.intensity_cps = 500.0 + 97.0 * (i % 20);
  spec.source = {0.5 + (i * 37 % 90) / 10.0, 0.5 + (i * 53 % 90) / 10.0};
  spec.start = {i % 3, (i / 3) % 3};
  SearchEnv env{SearchEnvOptions()};
  while (!env.Reset(area, spec).ok()) spec.source.x = 0.5 + std::fmod(spec.source.x + 1.3, 9.0);
  return spec;
}

client::RemoteSearchOptions SearchOptions(int i) {
  client::RemoteSearchOptions o;
  o.policy_seed = i;
  o.env.max_steps = 60;
  o.refine_estimate = false;
  return o;
}

std::vector<Cell> Positions(const std::vector<Measurement>& path) {
  std::vector<Cell> cells;
  for (const Measurement& m : path) cells.push_back(m.position);
  return cells;
}

class FleetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(redis_.ready());
    for (int p = 0; p < kPlanners; ++p) {
      ports_.push_back(testing::StartOnFreePort(
          &planners_[p],
          [&](int port) {
            return std::vector<std::string>{
                RADSEARCH_PLANNER_BIN, "--listen",    Loopback(port), "--redis",
                redis_.address(),      "--log-level", "warn"};
          },
          dir_.str() + "/planner" + std::to_string(p) + ".log"));
      ASSERT_NE(ports_[p], 0) << "planner " << p << " did not start";
    }
    proxy_port_ = testing::StartOnFreePort(
        &proxy_,
        [&](int port) {
          return std::vector<std::string>{"env",
                                          "RADSEARCH_PROXY_LISTEN=" + Loopback(port),
                                          "RADSEARCH_PLANNER1=" + Loopback(ports_[0]),
                                          "RADSEARCH_PLANNER2=" + Loopback(ports_[1]),
                                          "RADSEARCH_PLANNER3=" + Loopback(ports_[2]),
                                          "haproxy",
                                          "-db",
                                          "-f",
                                          RADSEARCH_HAPROXY_CFG};
        },
        dir_.str() + "/haproxy.log");
    ASSERT_NE(proxy_port_, 0) << "haproxy did not start";
    store_ = testing::ShippedStoreCopy(dir_.str() + "/store");
    // The trainers' recipe checkpoints often, so that a job taken over resumes well in.
    nlohmann::json recipe = rl::FineTuneRecipe().ToJson();
    recipe.erase("layouts");
    recipe["checkpoint_every_episodes"] = 25;
    std::ofstream(dir_.str() + "/recipe.json") << recipe.dump();
    for (int t = 0; t < kTrainers; ++t) {
      trainer_ports_.push_back(testing::StartOnFreePort(
          &trainers_[t],
          [&](int port) {
            return std::vector<std::string>{RADSEARCH_TRAINER_BIN,
                                            "--listen",
                                            Loopback(port),
                                            "--store",
                                            store_,
                                            "--redis",
                                            redis_.address(),
                                            "--job-lease",
                                            std::to_string(kJobLeaseSeconds),
                                            "--worker-name",
                                            "t" + std::to_string(t),
                                            "--threads",
                                            "1",
                                            "--eval-searches",
                                            "5",
                                            "--recipe",
                                            dir_.str() + "/recipe.json",
                                            "--log-level",
                                            "warn"};
          },
          dir_.str() + "/trainer" + std::to_string(t) + ".log"));
      ASSERT_NE(trainer_ports_[t], 0) << "trainer " << t << " did not start";
    }
  }

  testing::ScratchDir dir_;
  testing::RedisServer redis_;
  std::vector<int> ports_;
  std::vector<ChildProcess> planners_ = std::vector<ChildProcess>(kPlanners);
  ChildProcess proxy_;
  int proxy_port_ = 0;
  std::string store_;
  std::vector<int> trainer_ports_;
  std::vector<ChildProcess> trainers_ = std::vector<ChildProcess>(kTrainers);
};

TEST_F(FleetTest, NoSearchOrJobIsLostWhenAPlannerAndATrainerAreKilled) {
  // A fine-tune job, submitted as the searches start; the other jobs come once the worker that
  // runs it has been killed.
  std::vector<std::unique_ptr<client::TrainerClient>> trainer;
  for (int t = 0; t < kTrainers; ++t) {
    trainer.push_back(
        std::make_unique<client::TrainerClient>(client::MakeChannel(Loopback(trainer_ports_[t]))));
  }
  auto submit = [&](client::TrainerClient& to, int seed, int episodes) {
    v1::FineTuneRequest r;
    *r.add_layouts() = server::AreaToProto(OneWallArea());
    r.set_episodes(episodes);
    r.set_seed(seed);
    absl::StatusOr<v1::Job> job = to.Submit(r);
    EXPECT_TRUE(job.ok()) << job.status();
    return job.ok() ? job->job_id() : "";
  };
  // What one planner process, alone, makes of every search.
  std::vector<std::vector<Cell>> expected(kSearches);
  {
    std::unique_ptr<planner::PlannerServer> alone = testing::StartPlanner();
    ASSERT_NE(alone, nullptr);
    client::PlannerClient c(client::MakeChannel(Loopback(alone->port())));
    for (int i = 0; i < kSearches; ++i) {
      absl::StatusOr<client::RemoteSearch> r =
          client::RunRemoteSearch(c, OneWallArea(), Spec(i), SearchOptions(i));
      ASSERT_TRUE(r.ok()) << r.status();
      expected[i] = Positions(r->record.path);
    }
  }
  std::vector<std::string> jobs = {submit(*trainer[0], 1, 600)};
  client::PlannerClient c(client::MakeChannel(Loopback(proxy_port_)));
  std::atomic<int> observed{0};
  std::atomic<int> killed_at{-1};
  std::mutex mu;
  std::vector<std::string> failures;
  std::vector<int> resumed(kSearches, 0);
  std::vector<std::vector<Cell>> got(kSearches);
  std::vector<std::thread> searches;
  for (int i = 0; i < kSearches; ++i) {
    searches.emplace_back([&, i] {
      absl::StatusOr<client::RemoteSearch> r =
          client::RunRemoteSearch(c, OneWallArea(), Spec(i), SearchOptions(i),
                                  [&](const std::vector<Measurement>&, const v1::Guidance&) {
                                    // Measuring takes a moment; the searches overlap for the whole
                                    // run.
                                    std::this_thread::sleep_for(std::chrono::milliseconds(20));
                                    ++observed;
                                  });
      std::lock_guard<std::mutex> lock(mu);
      if (!r.ok()) {
        failures.push_back("search " + std::to_string(i) + ": " + r.status().ToString());
        return;
      }
      got[i] = Positions(r->record.path);
      resumed[i] = r->resumed;
    });
  }
  // In the middle of the run: one planner goes, as in a crash.
  ASSERT_TRUE(WaitFor([&] { return observed.load() >= 1500; }, 120.0));
  killed_at = observed.load();
  planners_[1].Kill(SIGKILL);
  // And the trainer worker in the middle of its job, while the other waits for work.
  int victim = -1;
  ASSERT_TRUE(WaitFor(
      [&] {
        absl::StatusOr<v1::Job> j = trainer[0]->Get(jobs[0]);
        if (!j.ok() || j->state() != v1::JOB_STATE_RUNNING || j->episodes_done() == 0) return false;
        victim = j->message() == "running on t1" ? 1 : 0;
        return true;
      },
      120.0))
      << "no trainer ran the job";
  trainers_[victim].Kill(SIGKILL);
  const auto trainer_killed = std::chrono::steady_clock::now();
  client::TrainerClient& survivor = *trainer[1 - victim];
  const std::string taker = "taken over by t" + std::to_string(1 - victim);
  ASSERT_TRUE(WaitFor(
      [&] {
        absl::StatusOr<v1::Job> j = survivor.Get(jobs[0]);
        return j.ok() && j->message().find(taker) != std::string::npos;
      },
      60.0))
      << survivor.Get(jobs[0]).value_or(v1::Job()).DebugString();
  const double takeover_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - trainer_killed).count();
  const v1::Job taken = survivor.Get(jobs[0]).value_or(v1::Job());
  EXPECT_NE(taken.message().find("resuming at episode"), std::string::npos) << taken.message();
  for (int j = 1; j < kJobs; ++j) jobs.push_back(submit(survivor, j + 1, 100));
  for (std::thread& t : searches) t.join();
  const int total = observed.load();
  EXPECT_GT(total, killed_at.load() + 500) << "the kill came at the end of the run";
  EXPECT_TRUE(failures.empty()) << failures.size() << " failed; first: " << failures.front();
  int replayed = 0;
  for (int i = 0; i < kSearches; ++i) {
    EXPECT_EQ(got[i], expected[i]) << "search " << i;
    replayed += resumed[i];
  }
  EXPECT_EQ(replayed, 0) << "searches the client had to replay";
  std::cout << kSearches << " searches, " << total << " measurements, planner 2 killed after "
            << killed_at.load() << "\n";
  // Every job ends, each with one published version; the orphan is taken over within a lease
  // (and the 1 s a free worker waits for work).
  EXPECT_LE(takeover_s, kJobLeaseSeconds + 1.5);
  std::cout << "job " << jobs[0] << " of the killed trainer taken over after " << takeover_s
            << " s (lease " << kJobLeaseSeconds << " s): " << taken.message() << "\n";
  for (const std::string& id : jobs) {
    v1::Job job;
    ASSERT_TRUE(WaitFor(
        [&] {
          job = survivor.Get(id).value_or(v1::Job());
          return server::JobEnded(job.state());
        },
        180.0))
        << id << ": " << job.message();
    EXPECT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << id << ": " << job.message();
    int published = 0;
    for (const ModelVersion& v : ModelStore(store_).List()) {
      published += v.metadata.value("job_id", "") == id ? 1 : 0;
    }
    EXPECT_EQ(published, 1) << id;
  }
}

}  // namespace
}  // namespace radsearch
