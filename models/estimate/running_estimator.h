// A source estimate cheap enough to refresh after every measurement of a live search, and
// the planner's stopping rule built on it.
#ifndef RADSEARCH_MODELS_ESTIMATE_RUNNING_ESTIMATOR_H_
#define RADSEARCH_MODELS_ESTIMATE_RUNNING_ESTIMATOR_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "models/estimate/ml_estimator.h"
#include "models/sim/area.h"
#include "models/sim/search_state.h"

namespace radsearch {

// The hypotheses of the running estimate: "the source lies in sub-square c", kSubPerNode
// of them (a 4 x 4 grid of 0.25 m squares) in each free node's square. A measurement at
// detector node v then has rate b + I * k(v, c), with k(v, c) the InverseSquareGain from v
// to the centre of c. Sub-squares matter next to the source: 1 / d^2 changes several-fold
// across one node's square there, and a node-sized hypothesis fits measurements around a
// source near a node's border so badly that the fit moves away from it. Elsewhere one
// whole-node candidate per node (k averaged over its square, standing for all its
// sub-squares) does as well at a sixteenth of the cost, except where a wall hides part of
// the square from a measurement: no source in it has the mean gain. EstimateRunning says
// which nodes get sub-squares.
// Rows are computed on first use of a detector node and kept. A row holds, per free node,
// its mean gain and which of its sub-squares the detector sees (6 bytes), and computes a
// sub-square's gain from them when asked. Thread-safe; shared by every search on the same
// area.
class CandidateGrid {
 public:
  static constexpr int kSubPerAxis = 4;
  static constexpr int kSubPerNode = kSubPerAxis * kSubPerAxis;

  explicit CandidateGrid(Area area);
  CandidateGrid(const CandidateGrid&) = delete;
  CandidateGrid& operator=(const CandidateGrid&) = delete;

  const Area& area() const { return area_; }
  // Free nodes.
  int size() const { return static_cast<int>(nodes_.size()); }
  Cell node(int k) const { return nodes_[k]; }
  // Candidates: c < num_sub_squares() is a sub-square of node(c / kSubPerNode); the
  // candidate num_sub_squares() + k is the whole of node(k).
  int num_sub_squares() const { return size() * kSubPerNode; }
  int num_candidates() const { return size() * (kSubPerNode + 1); }
  // The centre of the sub-square or node.
  Point candidate(int c) const;

  struct Rows;
  // k(detector, c) for every candidate c: InverseSquareGain to a sub-square's centre (as a
  // float), for a whole node the mean over its sub-squares. Cheap to copy.
  class Row {
   public:
    float operator[](int c) const;
    // out[i] = (*this)[index[i]] for i < m (as doubles), in one pass.
    void Gather(const int* index, int m, double* out) const;

   private:
    friend class CandidateGrid;
    const CandidateGrid* grid_ = nullptr;
    const Rows* rows_ = nullptr;
    Point detector_;
  };
  // `detector` must be free. The row lives as long as the grid.
  Row KernelFrom(Cell detector) const;
  // The free nodes k (indices) that a wall hides from `detector` in part: some of their
  // sub-squares are seen, some are not, and the mean gain fits no source in the square.
  const std::vector<int>& PartlyHiddenFrom(Cell detector) const;
  // The rows computed so far, bytes.
  std::int64_t MemoryBytes() const;
  // The bytes one more row takes.
  std::int64_t RowBytes() const;

  struct Rows {
    std::unique_ptr<float[]> nodes;         // Per free node: the mean gain over its square.
    std::unique_ptr<std::uint16_t[]> seen;  // Per free node: bit `sub` = sub-square seen.
    std::vector<int> partly_hidden;
  };

 private:
  const Rows& RowsFrom(Cell detector) const;

  Area area_;
  std::vector<Cell> nodes_;
  mutable std::mutex mu_;  // Serialises the computation of new rows.
  // Per detector node; null until first used, then set once (read without the lock).
  mutable std::unique_ptr<std::atomic<const Rows*>[]> rows_;
  mutable std::vector<std::unique_ptr<Rows>> storage_;
  mutable std::atomic<std::int64_t> row_count_{0};
};

struct RunningEstimatorOptions {
  double background_cps = 25.0;  // Known background rate.
  // has_signal needs log L(best source) - log L(background only) at least this large
  // (as MlEstimatorOptions::min_log_likelihood_ratio).
  double min_log_likelihood_ratio = 10.0;
  // Bounds on each candidate's profile intensity (0 <= min < max), as
  // MlEstimatorOptions::min_intensity_cps and max_intensity_cps.
  double min_intensity_cps = 0.0;
  double max_intensity_cps = 1e8;
  // probability_near_detector is for the source lying within this distance (metres) of
  // the detector's node. 0.75 m takes in the whole of the node's square (its corners are
  // 0.71 m away), so a source at a border or a corner shared by several nodes is reached
  // from each of them, and little beyond.
  double reach_radius = 0.75;
  // Sub-squares at every node instead of only where they matter (for comparisons).
  bool sub_squares_everywhere = false;
};

struct RunningEstimate {
  // Position: the posterior mean over the sub-squares of the most likely one's node and
  // its 8 neighbours (the local refinement); sigma_x, sigma_y: the posterior spread about
  // the most likely sub-square over all of them, at least 0.2 m (the fit can settle a
  // sub-square off the source); intensity and its sigma from the profile at the most
  // likely one.
  SourceEstimate estimate;
  // The posterior spread about the most likely sub-square (the sigmas without their
  // floor): large when a second mode (a mirror image across the path) is about as likely.
  double spread_x = 0.0;
  double spread_y = 0.0;
  // Posterior probability (uniform prior over the sub-squares, intensity profiled out)
  // that the source lies within options.reach_radius of the detector's node; 0 without a
  // signal. The planner's stopping rule.
  double probability_near_detector = 0.0;
};

// The estimate after the measurements in `state` (which must be on grid.area()). One
// intensity profile per candidate over the visited nodes: every node whole, then the
// sub-squares of the nodes where the source may be, next to the detector, near a clear
// signal or partly hidden from a measurement (running_estimator.cc). `warm`
// (grid.num_candidates() floats, or null) holds each candidate's intensity from the
// previous call and is updated: Newton then starts close to the answer. Thread-safe for
// distinct `warm` buffers.
RunningEstimate EstimateRunning(const CandidateGrid& grid, const SearchState& state,
                                const RunningEstimatorOptions& options, float* warm = nullptr);

// The maximum-likelihood options with the background and intensity bounds of `options`.
MlEstimatorOptions MlOptionsOf(const RunningEstimatorOptions& options);

// The estimate a search ends with (the planner's EndSearch with refine_estimate, and `radsearch
// estimate` from a survey's log): the maximum-likelihood fit of all `measurements`
// (EstimateSource, with the background and intensity bounds of `options`). Its standard errors
// come from the curvature at the maximum and cannot see a second mode as likely as the first (a
// mirror image across a straight path); the running estimate's posterior spread covers every
// candidate. So where `last` (the running estimate after the same measurements, or null) sees a
// source too, the larger of the two stands. Fails as EstimateSource does (no measurements).
absl::StatusOr<SourceEstimate> RefineEstimate(const Area& area,
                                              const std::vector<Measurement>& measurements,
                                              const RunningEstimatorOptions& options,
                                              const RunningEstimate* last);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_ESTIMATE_RUNNING_ESTIMATOR_H_
