// Planner figures: the server-side cost of one Observe, memory per idle session, the Observe
// latency and throughput a client sees over loopback gRPC, and a cheap session's latency while
// heavy (bayes, 64 x 64) sessions loop, with the heavy-decision pool and without it.
//
//   build/tests/bench/radsearch-bench-planner [--sessions 10000] [--seconds 10] [--heavy-sessions
//   6]
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include "client/load_generator.h"
#include "client/planner_client.h"
#include "models/eval/machine.h"
#include "models/policy/policy_registry.h"
#include "models/sim/scenarios.h"
#include "models/sim/search_env.h"
#include "server/common/tls.h"
#include "server/planner/planner_server.h"

namespace radsearch {
namespace {

const std::string kRover = "bench";

using Clock = std::chrono::steady_clock;

// Resident set size of this process, bytes (from /proc/self/statm).
double ResidentBytes() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

// SessionManager::Observe alone: searches of the default dqn policy on the empty area.
void ObserveCost(planner::SessionManager& sessions, int searches) {
  const TestScenarios scenarios(Area::Empty(10, 10), {0, 0}, 1000.0);
  std::vector<double> us;
  SearchEnvOptions eo;
  eo.end_at_source = false;
  SearchEnv env(eo);
  for (int i = 0; i < searches; ++i) {
    const Scenario sc = scenarios.Generate(DeriveSeed(7, static_cast<std::uint64_t>(i)));
    env.Reset(sc.area, sc.spec).IgnoreError();
    planner::StartParams p;
    p.owner = kRover;
    p.owner = kRover;
    p.area = sc.area;
    p.start = sc.spec.start;
    const std::string id = sessions.StartSearch(p)->session_id;
    Measurement m = env.first_measurement();
    while (true) {
      const Clock::time_point t0 = Clock::now();
      absl::StatusOr<planner::GuidanceResult> g = sessions.Observe(id, kRover, m);
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      if (!g.ok() || g->ended() || env.done()) break;
      m = env.Step(*g->next_move).measurement;
    }
    sessions.EndSearch(id, kRover).IgnoreError();
  }
  std::printf(
      "server-side Observe (in process, %zu observations, dqn, empty 10x10, 1000 cps): "
      "p50 %.1f us, p99 %.1f us, mean %.1f us\n",
      us.size(), Percentile(us, 0.5), Percentile(us, 0.99),
      std::accumulate(us.begin(), us.end(), 0.0) / static_cast<double>(us.size()));
}

// RSS growth over `n` sessions that have each taken their first measurement.
void IdleMemory(planner::SessionManager& sessions, int n) {
  planner::StartParams p;
  p.owner = kRover;
  p.area = Area::Empty(10, 10);
  std::vector<std::string> ids;
  // One session first, so that the model, the area's kernels and the thread buffers exist.
  ids.push_back(sessions.StartSearch(p)->session_id);
  sessions.Observe(ids.back(), kRover, {{0, 0}, 30, 1}).IgnoreError();
  const double before = ResidentBytes();
  for (int i = 0; i < n; ++i) {
    absl::StatusOr<planner::StartResult> r = sessions.StartSearch(p);
    if (!r.ok()) {
      std::printf("StartSearch failed: %s\n", std::string(r.status().message()).c_str());
      return;
    }
    ids.push_back(r->session_id);
    sessions.Observe(ids.back(), kRover, {{0, 0}, 30, 1}).IgnoreError();
  }
  const double after = ResidentBytes();
  std::printf(
      "idle sessions: %d with one measurement each: %.0f bytes (%.2f KiB) of memory "
      "each (RSS %.1f -> %.1f MiB)\n",
      n, (after - before) / n, (after - before) / n / 1024.0, before / 1048576.0,
      after / 1048576.0);
  for (const std::string& id : ids) sessions.EndSearch(id, kRover).IgnoreError();
  const double ended = ResidentBytes();
  sessions.SweepIdle();  // Gives the ended sessions' memory back.
  std::printf("after they end: RSS %.1f MiB, and %.1f MiB after the next sweep\n",
              ended / 1048576.0, ResidentBytes() / 1048576.0);
}

// One load run over a channel with `tls`; `security` names it in the figures' line.
void Loopback(planner::PlannerServer& server, int sessions, double seconds,
              const server::ClientCredentials& tls = {},
              const std::string& security = "plaintext") {
  client::LoadOptions o;
  o.sessions = sessions;
  o.seconds = seconds;
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
      server::MakeClientChannel("127.0.0.1:" + std::to_string(server.port()), tls);
  absl::StatusOr<client::LoadReport> r =
      channel.ok() ? client::RunLoad(*channel, o) : channel.status();
  if (!r.ok()) {
    std::printf("load failed: %s\n", std::string(r.status().message()).c_str());
    return;
  }
  std::printf(
      "loopback gRPC (%s), %d session(s), %.0f s: %.0f observations/s, Observe latency p50 "
      "%.0f us, p90 %.0f us, p99 %.0f us (%lld errors)\n",
      security.c_str(), sessions, r->seconds, r->observations_per_second, r->p50_us, r->p90_us,
      r->p99_us, static_cast<long long>(r->errors));
}

// A cheap session's Observe latency alone, then while `heavy` bayes sessions on 64 x 64 loop
// (their decisions run on the planner's heavy-decision pool).
void Starvation(planner::PlannerServer& server, int heavy, double seconds) {
  const std::shared_ptr<grpc::Channel> channel =
      *server::MakeClientChannel("127.0.0.1:" + std::to_string(server.port()), {});
  client::LoadOptions cheap;
  cheap.sessions = 1;
  cheap.seconds = seconds;
  cheap.policy = "dqn";
  absl::StatusOr<client::LoadReport> idle = client::RunLoad(channel, cheap);
  client::LoadOptions bayes;
  bayes.sessions = heavy;
  bayes.seconds = seconds + 3.0;
  bayes.policy = "bayes";
  bayes.area = Area::Empty(64, 64);
  absl::StatusOr<client::LoadReport> loaded_heavy;
  std::thread load([&] { loaded_heavy = client::RunLoad(channel, bayes); });
  std::this_thread::sleep_for(std::chrono::seconds(2));  // The bayes sessions are under way.
  absl::StatusOr<client::LoadReport> loaded = client::RunLoad(channel, cheap);
  load.join();
  if (!idle.ok() || !loaded.ok() || !loaded_heavy.ok()) {
    std::printf("starvation run failed\n");
    return;
  }
  std::printf(
      "starvation: dqn Observe p50 %.0f us (p99 %.0f) alone, %.0f us (p99 %.0f) while %d bayes "
      "sessions on 64 x 64 loop (%.1f observations/s, p50 %.1f ms): %.2fx\n",
      idle->p50_us, idle->p99_us, loaded->p50_us, loaded->p99_us, heavy,
      loaded_heavy->observations_per_second, loaded_heavy->p50_us / 1000.0,
      loaded->p50_us / idle->p50_us);
}

int Main(int argc, char** argv) {
  int idle = 10000;
  double seconds = 10.0;
  int searches = 500;
  std::string tls_dir = RADSEARCH_TLS_DIR;
  int heavy = 6;
  CLI::App app{"radsearch-bench-planner: planner speed and memory figures"};
  app.add_option("--sessions", idle, "idle sessions for the memory figure")->capture_default_str();
  app.add_option("--seconds", seconds, "measuring time of each loopback run")
      ->capture_default_str();
  app.add_option("--searches", searches, "searches for the in-process Observe cost")
      ->capture_default_str();
  app.add_option("--tls-dir", tls_dir,
                 "folder of ca.pem, server.pem / .key and client.pem / .key for the mutual-TLS "
                 "runs (the test certificates by default; empty: no TLS runs)")
      ->capture_default_str();
  app.add_option("--heavy-sessions", heavy,
                 "bayes sessions on 64 x 64 looping in the starvation run (0: no such run)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::printf("radsearch-bench-planner on %s\n", MachineDescription().c_str());
  spdlog::set_level(spdlog::level::warn);

  planner::PlannerOptions po;
  po.listen = "127.0.0.1:0";
  po.sessions.max_sessions = idle + 100;
  po.sessions.max_large_sessions = idle + 100;  // A default model may keep a posterior.
  po.sessions.max_session_memory_bytes = std::int64_t{1} << 40;
  absl::StatusOr<std::unique_ptr<planner::PlannerServer>> server =
      planner::PlannerServer::Create(po);
  if (!server.ok()) {
    std::printf("cannot start the planner: %s\n", server.status().ToString().c_str());
    return 1;
  }
  ObserveCost((*server)->sessions(), searches);
  IdleMemory((*server)->sessions(), idle);
  Loopback(**server, 1, seconds);
  Loopback(**server, 64, seconds);
  if (heavy > 0) {
    Starvation(**server, heavy, seconds);
    // The same without the pool: the heavy decisions on gRPC's threads with the rest.
    planner::PlannerOptions inline_heavy = po;
    inline_heavy.heavy_threads = -1;
    absl::StatusOr<std::unique_ptr<planner::PlannerServer>> unpooled =
        planner::PlannerServer::Create(inline_heavy);
    if (unpooled.ok()) {
      std::printf("without the heavy-decision pool: ");
      Starvation(**unpooled, heavy, seconds);
    }
  }
  if (tls_dir.empty()) return 0;

  // The same load over mutual TLS: what a planner serving detectors over a network pays.
  (*server)->Shutdown();
  po.tls = {tls_dir + "/server.pem", tls_dir + "/server.key", tls_dir + "/ca.pem"};
  server = planner::PlannerServer::Create(po);
  if (!server.ok()) {
    std::printf("cannot start the TLS planner: %s\n", server.status().ToString().c_str());
    return 1;
  }
  server::ClientCredentials tls;
  tls.ca_file = tls_dir + "/ca.pem";
  tls.cert_file = tls_dir + "/client.pem";
  tls.key_file = tls_dir + "/client.key";
  Loopback(**server, 1, seconds, tls, "mutual TLS");
  Loopback(**server, 64, seconds, tls, "mutual TLS");
  return 0;
}

}  // namespace
}  // namespace radsearch

int main(int argc, char** argv) { return radsearch::Main(argc, argv); }
