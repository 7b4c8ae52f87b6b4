// The fleet on one machine, for real: one Redis, three planner processes sharing their
// searches through it (--redis), and haproxy with deploy/proxy/haproxy.cfg in front of them.
// Concurrent simulated searches run through the proxy while one planner is SIGKILLed.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include "client/call.h"
#include "client/planner_client.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"
#include "tests/support/child_process.h"
#include "tests/support/loopback.h"
#include "tests/support/redis_server.h"
#include "tests/support/scratch_dir.h"

namespace radsearch {
namespace {

using testing::ChildProcess;
using testing::FreeLoopbackPort;
using testing::Listening;
using testing::Loopback;
using testing::WaitFor;

constexpr int kPlanners = 3;
constexpr int kSearches = 256;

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
      ports_.push_back(FreeLoopbackPort());
      planners_.emplace_back(
          std::vector<std::string>{RADSEARCH_PLANNER_BIN, "--listen", Loopback(ports_[p]),
                                   "--redis", redis_.address(), "--log-level", "warn"},
          dir_.str() + "/planner" + std::to_string(p) + ".log");
    }
    for (int p = 0; p < kPlanners; ++p) {
      ASSERT_TRUE(WaitFor([&] { return Listening(ports_[p]); })) << "planner " << p;
    }
    proxy_port_ = FreeLoopbackPort();
    proxy_.Start(
        {"env", "RADSEARCH_PROXY_LISTEN=" + Loopback(proxy_port_),
         "RADSEARCH_PLANNER1=" + Loopback(ports_[0]), "RADSEARCH_PLANNER2=" + Loopback(ports_[1]),
         "RADSEARCH_PLANNER3=" + Loopback(ports_[2]), "haproxy", "-db", "-f",
         RADSEARCH_HAPROXY_CFG},
        dir_.str() + "/haproxy.log");
    ASSERT_TRUE(WaitFor([&] { return Listening(proxy_port_); })) << "haproxy did not start";
  }

  testing::ScratchDir dir_;
  testing::RedisServer redis_;
  std::vector<int> ports_;
  std::vector<ChildProcess> planners_;
  ChildProcess proxy_;
  int proxy_port_ = 0;
};

TEST_F(FleetTest, SearchesThroughTheProxyLoseNothingWhenAPlannerIsKilled) {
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
}

}  // namespace
}  // namespace radsearch
