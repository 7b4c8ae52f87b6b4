// A source estimate cheap enough to refresh after every measurement of a live search, and
// the planner's stopping rule built on it.
#ifndef RADSEARCH_MODELS_ESTIMATE_RUNNING_ESTIMATOR_H_
#define RADSEARCH_MODELS_ESTIMATE_RUNNING_ESTIMATOR_H_

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include "models/estimate/ml_estimator.h"
#include "models/sim/area.h"
#include "models/sim/search_state.h"

namespace radsearch {

// The hypotheses of the running estimate: "the source lies in free node c", one per free
// node. A measurement at detector node v then has rate b + I * k(v, c), where the kernel
// k(v, c) is InverseSquareGain averaged over a 4 x 4 grid of points spread evenly over the
// square of c (the source is somewhere in the square, not at its centre).
// Kernel rows are computed on first use of a detector node and kept. Thread-safe; shared
// by every search on the same area.
class CandidateGrid {
 public:
  explicit CandidateGrid(Area area);
  CandidateGrid(const CandidateGrid&) = delete;
  CandidateGrid& operator=(const CandidateGrid&) = delete;

  const Area& area() const { return area_; }
  int size() const { return static_cast<int>(nodes_.size()); }
  Cell node(int k) const { return nodes_[k]; }

  // k(detector, node(c)) for every candidate c; `detector` must be free. The row lives as
  // long as the grid.
  const double* KernelFrom(Cell detector) const;

 private:
  Area area_;
  std::vector<Cell> nodes_;
  mutable std::mutex mu_;  // Serialises the computation of new rows.
  // Per detector node; null until first used, then set once (read without the lock).
  mutable std::unique_ptr<std::atomic<const double*>[]> rows_;
  mutable std::vector<std::unique_ptr<double[]>> storage_;
};

struct RunningEstimatorOptions {
  double background_cps = 25.0;  // Known background rate.
  // has_signal needs log L(best source) - log L(background only) at least this large
  // (as MlEstimatorOptions::min_log_likelihood_ratio).
  double min_log_likelihood_ratio = 10.0;
  double max_intensity_cps = 1e8;
};

struct RunningEstimate {
  // Position: the posterior mean over the most likely node and its 8 neighbours (the
  // sub-node refinement); sigma_x, sigma_y: the posterior spread over all nodes, at least
  // a node's own 1 / sqrt(12) m; intensity and its sigma from the profile at the most
  // likely node.
  SourceEstimate estimate;
  // Posterior probability (uniform prior over the free nodes, intensity profiled out)
  // that the source lies in the detector's node; 0 without a signal.
  double probability_at_detector = 0.0;
};

// The estimate after the measurements in `state` (which must be on grid.area()). One
// intensity profile per free node over the visited nodes. `warm` (grid.size() floats, or
// null) holds each node's intensity from the previous call and is updated: Newton then
// starts close to the answer. Thread-safe for distinct `warm` buffers.
RunningEstimate EstimateRunning(const CandidateGrid& grid, const SearchState& state,
                                const RunningEstimatorOptions& options, float* warm = nullptr);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_ESTIMATE_RUNNING_ESTIMATOR_H_
