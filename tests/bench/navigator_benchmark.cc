// Decision time and memory of the learned navigator (a detector-window dqn model): one
// posterior update, the window written and one forward pass per move.
//   build/tests/bench/radsearch-bench-navigator [--model PATH]
// Without --model (or with one that does not load) a freshly initialised network of the
// shipped architecture stands in: the cost does not depend on the weights.
#include <benchmark/benchmark.h>

#include <cstring>
#include <memory>
#include <string>

#include "models/nn/model_file.h"
#include "models/policy/dqn_policy.h"
#include "models/rl/imitation_trainer.h"
#include "models/sim/site_layouts.h"
#include "tests/bench/decision_loop.h"

namespace radsearch {
namespace {

std::shared_ptr<const nn::QNetwork>& Network() {
  static std::shared_ptr<const nn::QNetwork> net;
  return net;
}

// First argument: the side; second: 0 an open area, 1 a building floor (seed 11).
void BM_NavigatorDecision(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const Area area = state.range(1) == 0
                        ? Area::Empty(side, side)
                        : *GenerateSite({SiteFamily::kBuildingFloor, side, side, 11});
  DqnPolicy policy(Network(), DqnPolicy::kDefaultRevisitPenalty);
  PlayDecisions(state, area, policy, 0.0);
  state.SetLabel(state.range(1) == 0 ? "open" : "floor");
}
BENCHMARK(BM_NavigatorDecision)
    ->Args({10, 0})
    ->Args({20, 1})
    ->Args({32, 1})
    ->Args({64, 0})
    ->Args({64, 1})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace radsearch

int main(int argc, char** argv) {
  using namespace radsearch;
  std::string model;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--model") == 0 && i + 1 < argc) {
      model = argv[++i];
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  absl::StatusOr<nn::QNetwork> net =
      model.empty() ? absl::NotFoundError("no model") : nn::LoadModel(model);
  if (!net.ok()) {
    net = nn::QNetwork::Create(rl::DefaultWindowSpec());
    net->Init(1);
  }
  Network() = std::make_shared<const nn::QNetwork>(*std::move(net));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
