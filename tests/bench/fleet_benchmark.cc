// Fleet figures: what sharing the searches through Redis costs an Observe (p50, p99, Redis
// commands per Observe) against a planner that keeps them in its process; the time a replica
// takes to rebuild a search of 100 measurements and answer; and the observations per second
// of 1, 2 and 3 planner processes behind haproxy (deploy/proxy/haproxy.cfg), each pinned to a
// core where the machine has enough. Starts its own redis-server and haproxy on 127.0.0.1.
//
//   build/tests/bench/radsearch-bench-fleet [--seconds 5] [--sessions 64] [--rebuilds 50]
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "client/call.h"
#include "client/load_generator.h"
#include "models/eval/machine.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"
#include "server/common/redis_client.h"
#include "server/planner/planner_server.h"
#include "server/planner/session_store.h"
#include "tests/support/child_process.h"

namespace radsearch {
namespace {

using testing::ChildProcess;
using testing::FreeLoopbackPort;
using testing::StartOnFreePort;
using Clock = std::chrono::steady_clock;

std::string Loopback(int port) { return "127.0.0.1:" + std::to_string(port); }

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

std::int64_t RedisCommandsProcessed(server::RedisClient& redis) {
  absl::StatusOr<server::RedisReply> info = redis.Command({"INFO", "stats"});
  if (!info.ok()) return 0;
  const std::string key = "total_commands_processed:";
  const size_t at = info->str.find(key);
  return at == std::string::npos ? 0 : std::atoll(info->str.c_str() + at + key.size());
}

client::LoadReport Load(const std::string& address, int sessions, double seconds) {
  client::LoadOptions o;
  o.sessions = sessions;
  o.seconds = seconds;
  absl::StatusOr<client::LoadReport> r = client::RunLoad(client::MakeChannel(address), o);
  if (!r.ok()) {
    std::fprintf(stderr, "load on %s failed: %s\n", address.c_str(), r.status().ToString().c_str());
    return {};
  }
  if (r->errors > 0)
    std::fprintf(stderr, "  %lld errors: %s\n", (long long)r->errors, r->first_error.c_str());
  return *r;
}

// One planner in this process, in-process or sharing through `redis`: Observe latency of one
// session, throughput of `sessions`, Redis commands per Observe.
void ObserveCost(const std::string& redis_address, server::RedisClient& redis, int sessions,
                 double seconds) {
  std::printf("\n== one planner in this process, 10 x 10 empty area, default policy (dqn)\n");
  std::printf("%-24s %9s %9s %12s %12s %12s\n", "sessions", "p50 us", "p99 us", "obs/s",
              "calls/obs", "commands/obs");
  for (const bool shared : {false, true}) {
    planner::PlannerOptions po;
    po.listen = "127.0.0.1:0";
    if (shared) po.redis.address = redis_address;
    absl::StatusOr<std::unique_ptr<planner::PlannerServer>> p = planner::PlannerServer::Create(po);
    if (!p.ok()) {
      std::fprintf(stderr, "planner: %s\n", p.status().ToString().c_str());
      return;
    }
    const std::string address = Loopback((*p)->port());
    for (const int n : {1, sessions}) {
      const std::int64_t commands_before = RedisCommandsProcessed(redis);
      const std::int64_t calls_before = shared ? (*p)->redis()->commands() : 0;
      const client::LoadReport r = Load(address, n, seconds);
      // Every call of the run, its warm-up, starts and ends included, over its Observes
      // (estimated for the warm-up second at the measured rate): the planner's calls to Redis,
      // and the commands Redis ran for them (its scripts' own included).
      const double observes = r.observations_per_second * (seconds + 1.0);
      const double calls = shared ? (*p)->redis()->commands() - calls_before : 0;
      const double commands = RedisCommandsProcessed(redis) - commands_before;
      std::printf("%-24s %9.0f %9.0f %12.0f %12.2f %12.2f\n",
                  (std::string(shared ? "redis, " : "in-process, ") + std::to_string(n)).c_str(),
                  r.p50_us, r.p99_us, r.observations_per_second,
                  observes > 0 ? calls / observes : 0.0,
                  observes > 0 && shared ? commands / observes : 0.0);
    }
  }
}

// A search of `measurements` measurements filed by one replica, rebuilt by another that answers
// the last one again (a retried call): the time from the call to its answer.
void RebuildCost(server::RedisClient& redis, const std::string& policy, int measurements,
                 int rebuilds) {
  const std::string store_dir = PretrainedStoreDir();
  planner::ModelRegistry::Options ro;
  ro.store_dir = store_dir;
  ro.poll_seconds = 0;
  std::unique_ptr<planner::ModelRegistry> registry = *planner::ModelRegistry::Create(ro);
  planner::SessionStore store(&redis, {});
  planner::SessionManager::Options so;
  so.store = &store;
  so.sweep_seconds = 0;
  so.max_steps_limit = 100000;
  planner::SessionManager first(so, registry.get());
  planner::StartParams p;
  p.owner = "bench";
  p.area = Area::Empty(10, 10);
  p.policy = policy;
  p.max_steps = measurements + 10;
  absl::StatusOr<planner::StartResult> started = first.StartSearch(p);
  if (!started.ok()) {
    std::fprintf(stderr, "%s: %s\n", policy.c_str(), started.status().ToString().c_str());
    return;
  }
  const std::string id = started->session_id;
  // A source too weak to be found: the search goes on for every measurement.
  SearchEnvOptions eo;
  eo.end_at_source = false;
  eo.max_steps = measurements + 10;
  SearchEnv env(eo);
  if (absl::Status s = env.Reset(p.area, {{0, 0}, {8.6, 8.7}, 0.0, 3}); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return;
  }
  Measurement m = env.first_measurement();
  for (int i = 1; i <= measurements; ++i) {
    absl::StatusOr<planner::GuidanceResult> g = first.Observe(id, "bench", m, i);
    if (!g.ok() || g->ended()) {
      std::fprintf(stderr, "the %s search ended at %d\n", policy.c_str(), i);
      return;
    }
    if (i < measurements) m = env.Step(*g->next_move).measurement;
  }
  std::vector<double> ms;
  for (int r = 0; r < rebuilds; ++r) {
    planner::SessionManager other(so, registry.get());
    const Clock::time_point t = Clock::now();
    absl::StatusOr<planner::GuidanceResult> g = other.Observe(id, "bench", m, measurements);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t).count());
    if (!g.ok()) std::fprintf(stderr, "rebuild: %s\n", g.status().ToString().c_str());
  }
  std::printf(
      "%-8s %4d measurements: rebuilt and answered in p50 %.2f ms, p99 %.2f ms (%d rebuilds)\n",
      policy.c_str(), measurements, Percentile(ms, 0.5), Percentile(ms, 0.99), rebuilds);
  first.EndSearch(id, "bench").IgnoreError();
}

// 1..3 planner processes (radsearch-planner --redis) behind haproxy.
void Scaling(const std::string& redis_address, int sessions, double seconds) {
  const unsigned cpus = std::max(1u, std::thread::hardware_concurrency());
  std::printf("\n== planner processes behind haproxy, %d sessions, %u CPUs\n", sessions, cpus);
  std::printf("%-10s %-14s %9s %9s %12s\n", "planners", "pinned to", "p50 us", "p99 us", "obs/s");
  for (int n = 1; n <= 3; ++n) {
    std::vector<int> ports;
    std::vector<ChildProcess> planners(n);
    std::string pinned;
    for (int i = 0; i < n; ++i) {
      const std::string cpu = std::to_string(i % cpus);
      pinned += (i > 0 ? "," : "") + cpu;
      ports.push_back(StartOnFreePort(&planners[i], [&](int port) {
        return std::vector<std::string>{RADSEARCH_PLANNER_BIN,
                                        "--listen",
                                        Loopback(port),
                                        "--redis",
                                        redis_address,
                                        "--cpus",
                                        cpu,
                                        "--log-level",
                                        "warn"};
      }));
    }
    // Entries past n point at a free port: haproxy's checks take them out of turn.
    std::vector<std::string> unused;
    for (int i = n; i < 3; ++i) unused.push_back(Loopback(FreeLoopbackPort()));
    ChildProcess haproxy;
    const int proxy = StartOnFreePort(&haproxy, [&](int port) {
      std::vector<std::string> env = {"env", "RADSEARCH_PROXY_LISTEN=" + Loopback(port)};
      for (int i = 0; i < 3; ++i) {
        env.push_back("RADSEARCH_PLANNER" + std::to_string(i + 1) + "=" +
                      (i < n ? Loopback(ports[i]) : unused[i - n]));
      }
      for (const std::string a : {"haproxy", "-db", "-f", RADSEARCH_HAPROXY_CFG}) env.push_back(a);
      return env;
    });
    if (proxy == 0 || std::count(ports.begin(), ports.end(), 0) > 0) {
      std::fprintf(stderr, "a planner or haproxy did not start\n");
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // Checks settle.
    const client::LoadReport r = Load(Loopback(proxy), sessions, seconds);
    std::printf("%-10d %-14s %9.0f %9.0f %12.0f\n", n, pinned.c_str(), r.p50_us, r.p99_us,
                r.observations_per_second);
  }
}

int Main(int argc, char** argv) {
  int sessions = 64;
  double seconds = 5.0;
  int rebuilds = 50;
  std::string parts = "observe,rebuild,scaling";
  CLI::App app{
      "radsearch-bench-fleet: the cost of sharing searches through Redis, rebuilds, "
      "and planner processes behind haproxy"};
  app.add_option("--sessions", sessions, "concurrent searches of the throughput runs")
      ->capture_default_str();
  app.add_option("--seconds", seconds, "measuring time of each run")->capture_default_str();
  app.add_option("--rebuilds", rebuilds, "rebuilds timed per policy")->capture_default_str();
  app.add_option("--parts", parts, "which figures: observe, rebuild, scaling (comma-separated)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);
  std::printf("machine: %s\n", MachineDescription().c_str());

  ChildProcess redis_server;
  const int redis_port = StartOnFreePort(&redis_server, [](int port) {
    return std::vector<std::string>{
        "redis-server", "--port", std::to_string(port), "--bind", "127.0.0.1",
        "--save",       "",       "--appendonly",       "no"};
  });
  server::RedisClient::Options ro;
  ro.address = Loopback(redis_port);
  absl::StatusOr<std::unique_ptr<server::RedisClient>> connected =
      redis_port == 0 ? absl::UnavailableError("redis-server did not start")
                      : server::RedisClient::Connect(ro);
  if (!connected.ok()) {
    std::fprintf(stderr, "%s\n", connected.status().ToString().c_str());
    return 1;
  }
  std::unique_ptr<server::RedisClient> redis = *std::move(connected);

  const auto wanted = [&parts](const std::string& part) {
    return ("," + parts + ",").find("," + part + ",") != std::string::npos;
  };
  if (wanted("observe")) ObserveCost(ro.address, *redis, sessions, seconds);
  if (wanted("rebuild")) {
    std::printf("\n== rebuilding a search from its record (Redis on loopback)\n");
    for (const std::string policy : {"dqn", "bayes"}) RebuildCost(*redis, policy, 100, rebuilds);
  }
  if (wanted("scaling")) Scaling(ro.address, sessions, seconds);
  return 0;
}

}  // namespace
}  // namespace radsearch

int main(int argc, char** argv) { return radsearch::Main(argc, argv); }
