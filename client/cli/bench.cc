// radsearch bench: concurrent simulated searches against the planner.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/cli/cli_common.h"
#include "client/cli/command.h"
#include "client/load_generator.h"
#include "common/command_line.h"

namespace radsearch::client {
namespace {

struct BenchFlags {
  std::string server = "127.0.0.1:50051";
  int sessions = 64;
  double seconds = 10.0;
  std::string layout = "empty";
  double intensity = 1000.0;
  std::string policy;
  std::uint64_t seed = 1;
  bool json = false;
  double dwell = 0.0;
};

int Bench(const ChannelPtr& channel, const BenchFlags& f) {
  absl::StatusOr<Area> area = LoadLayout(f.layout, ShippedLayoutDir());
  if (!area.ok()) return Fail(area.status());
  LoadOptions o;
  o.sessions = f.sessions;
  o.seconds = f.seconds;
  o.area = *area;
  o.intensity_cps = f.intensity;
  o.policy = f.policy;
  o.seed = f.seed;
  o.dwell_seconds = f.dwell;
  if (!f.json) {
    std::fprintf(stderr, "%d sessions searching %s at %.0f cps through %s for %.0f s...\n",
                 f.sessions, f.layout.c_str(), f.intensity, f.server.c_str(), f.seconds);
  }
  absl::StatusOr<LoadReport> r = RunLoad(channel, o);
  if (!r.ok()) return Fail(r.status());
  if (f.json) {
    PrintJson({{"sessions", f.sessions},
               {"seconds", r->seconds},
               {"observations", r->observations},
               {"observations_per_second", r->observations_per_second},
               {"searches", r->searches},
               {"errors", r->errors},
               {"first_error", r->first_error},
               {"observe_latency_us",
                {{"p50", r->p50_us}, {"p90", r->p90_us}, {"p99", r->p99_us}, {"max", r->max_us}}}});
  } else {
    std::printf("%lld observations in %.1f s: %.0f observations/s, %lld searches, %lld errors\n",
                static_cast<long long>(r->observations), r->seconds, r->observations_per_second,
                static_cast<long long>(r->searches), static_cast<long long>(r->errors));
    std::printf("Observe latency: p50 %.0f us, p90 %.0f us, p99 %.0f us, max %.0f us\n", r->p50_us,
                r->p90_us, r->p99_us, r->max_us);
    if (!r->first_error.empty()) std::printf("first error: %s\n", r->first_error.c_str());
  }
  return r->errors == 0 ? 0 : 1;
}

}  // namespace

Command AddBenchCommand(CLI::App& tool) {
  auto f = std::make_shared<BenchFlags>();
  CLI::App* bench = tool.add_subcommand("bench",
                                        "load generator: concurrent simulated searches; prints "
                                        "Observe latency percentiles and observations per second");
  AddServerOption(bench, f->server, "planner address", "RADSEARCH_PLANNER");
  bench->add_option("--sessions", f->sessions, "concurrent searches")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  bench->add_option("--seconds", f->seconds, "measuring time")
      ->capture_default_str()
      ->check(Positive());
  bench->add_option("--layout", f->layout, LayoutHelp("the area of every search"))
      ->capture_default_str();
  bench->add_option("--intensity", f->intensity, "source intensity, cps")
      ->capture_default_str()
      ->check(NonNegative());
  bench->add_option("--policy", f->policy, "navigator; default: the planner's");
  bench
      ->add_option("--dwell", f->dwell,
                   "seconds each session waits between an answer and its next measurement, as "
                   "a detector dwells (0: at once, which measures the planner's throughput)")
      ->capture_default_str()
      ->check(NonNegative());
  AddSeedOption(*bench, &f->seed, "seeds the searches")->capture_default_str();
  bench->add_flag("--json", f->json, "JSON output");

  bench->footer(kTlsFooter);
  return {bench, [f](const server::ClientCredentials& tls) {
            return RunOn(f->server, tls, [&](const ChannelPtr& c) { return Bench(c, *f); });
          }};
}

}  // namespace radsearch::client
