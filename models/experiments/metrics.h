// The figures of the paper's experiments, computed from searches.
#ifndef RADSEARCH_MODELS_EXPERIMENTS_METRICS_H_
#define RADSEARCH_MODELS_EXPERIMENTS_METRICS_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "models/sim/geometry.h"
#include "models/sim/search_state.h"

namespace radsearch::experiments {

// Relative trapped time (paper Figures 10 and 11): the share of the moves of `path` (the
// start measurement first, then one per move) that end on a node where `trapped` holds.
// 0 for a search without moves.
double TrappedTime(const std::vector<Measurement>& path, const std::function<bool(Cell)>& trapped);

struct Interval {
  double mean = 0.0;
  double lo = 0.0;  // Percentile bootstrap bounds of the mean.
  double hi = 0.0;
};

// The mean of `values` with a percentile-bootstrap confidence interval at `level` (0.95:
// the 2.5 % and 97.5 % points of `resamples` resampled means), seeded. Empty: all zero.
Interval BootstrapMean(const std::vector<double>& values, double level, int resamples,
                       std::uint64_t seed);

// Share of searches that did not reach the source's node.
double FailureRate(const std::vector<bool>& found);

}  // namespace radsearch::experiments

#endif  // RADSEARCH_MODELS_EXPERIMENTS_METRICS_H_
