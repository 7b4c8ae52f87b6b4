// What a search has learned so far: the detector's history in the three planes of the
// paper. The same class serves the simulator, offline evaluation and a live session, so
// it is fed measurements, never the simulator itself.
#ifndef RADSEARCH_MODELS_SIM_SEARCH_STATE_H_
#define RADSEARCH_MODELS_SIM_SEARCH_STATE_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "models/sim/area.h"
#include "models/sim/geometry.h"

namespace radsearch {

// One dwell of the detector at a node.
struct Measurement {
  Cell position;
  double counts = 0.0;         // Counts registered during the dwell.
  double dwell_seconds = 1.0;  // Length of the dwell.
};

// Bounds on what a search may be told; larger values are refused as absurd. The largest
// background, and the largest count rate a measurement may report: above what the strongest
// source modelled (kMaxSourceIntensityCps, search_env.h) gives within the distance floor over
// the largest background.
inline constexpr double kMaxBackgroundCps = 1e9;
inline constexpr double kMaxCountRateCps = 1e10;
// The faintest background a search may assume: one count in about 17 minutes. (Below it,
// down to denormal numbers, the likelihoods lose their meaning.)
inline constexpr double kMinBackgroundCps = 1e-3;
inline constexpr double kMaxDwellSeconds = 3600.0;

// OK for a background rate in [kMinBackgroundCps, kMaxBackgroundCps]; INVALID_ARGUMENT naming
// `what` ("background_cps") and the value, exactly, otherwise.
absl::Status CheckBackground(double cps, const std::string& what = "the background");

// The detector's history on one area. Not thread-safe; one owner (an episode, a session).
class SearchState {
 public:
  // Plane values of the map plane.
  static constexpr float kFreeValue = 0.0f;
  static constexpr float kWallValue = 1.0f;
  static constexpr float kDetectorValue = 2.0f;
  static constexpr int kNumPlanes = 3;  // The paper's planes: map, relative rate, count.
  // With the optional fourth plane: the absolute level, log(1 + rate) / log(1 + kLogRateTop)
  // at visited nodes. The relative-rate plane cannot tell a far source from background
  // (both look flat); this one can.
  static constexpr int kLogRatePlanes = 4;
  static constexpr double kLogRateTop = 1e6;
  // The plane counts WriteNetworkInput can write (a network's fifth plane, the source
  // plane, is written from a posterior: models/estimate/source_plane.h).
  static constexpr bool WritesPlanes(int planes) {
    return planes == kNumPlanes || planes == kLogRatePlanes;
  }

  explicit SearchState(Area area);

  // Forgets every measurement and switches to `area`, keeping the buffers (cheap; used to
  // rebuild many states in a row).
  void Reset(const Area& area);

  // Checks that `m` could be the next measurement: the first may be at any free node,
  // every later one at the current node (a failed move) or a free 4-neighbour of it;
  // counts must be finite, >= 0 and a rate of at most kMaxCountRateCps; the dwell finite,
  // > 0 and at most kMaxDwellSeconds. Changes nothing.
  absl::Status Validate(const Measurement& m) const;

  // Validates `m` and adds it; on error nothing changes.
  absl::Status Observe(const Measurement& m);

  const Area& area() const { return area_; }
  bool started() const { return !history_.empty(); }
  // The node of the latest measurement; requires started().
  Cell position() const { return history_.back().position; }
  // Moves made so far: one fewer than the measurements (0 before the first).
  int steps() const { return history_.empty() ? 0 : static_cast<int>(history_.size()) - 1; }
  const std::vector<Measurement>& history() const { return history_; }

  // Mean count rate at `c` in counts per second over all its dwells (0 if unvisited).
  double MeanRate(Cell c) const;
  // Number of measurements taken at `c`.
  int MeasurementCount(Cell c) const;
  bool Visited(Cell c) const { return MeasurementCount(c) > 0; }
  // Total counts and total dwell seconds of the measurements at `c`.
  double SumCounts(Cell c) const { return sum_counts_[NodeIndex(c)]; }
  double SumDwell(Cell c) const { return sum_dwell_[NodeIndex(c)]; }
  // Largest MeanRate over the area (0 before the first measurement).
  double MaxMeanRate() const;

  // The padded planes are (width + 2) x (height + 2): a one-node border of walls around
  // the area. Index of area node (x, y) in a plane: (y + 1) * plane_width() + (x + 1).
  int plane_width() const { return area_.width() + 2; }
  int plane_height() const { return area_.height() + 2; }
  int plane_size() const { return plane_width() * plane_height(); }

  // Writes the network input, kNumPlanes * plane_size() floats, plane after plane:
  // map (border and walls 1, free 0, detector 2), mean rate divided by its maximum,
  // measurement count divided by its maximum (each left at 0 while its maximum is 0).
  void WriteNetworkInput(float* out) const {
    WriteNetworkInput(out, plane_width(), plane_height());
  }

  // The same planes embedded in larger ones of out_width x out_height (>= the plane size):
  // the area sits at the lower-left, one border node in, and everything outside it is
  // wall. A smaller area thus looks to a network like a larger one with walls around it.
  // `planes` is kNumPlanes, or kLogRatePlanes for the log-rate plane after the others
  // (WritesPlanes(planes) must hold).
  void WriteNetworkInput(float* out, int out_width, int out_height, int planes = kNumPlanes) const;

 private:
  int NodeIndex(Cell c) const { return area_.Index(c); }

  Area area_;
  std::vector<double> sum_counts_;  // Per node, row-major like Area.
  std::vector<double> sum_dwell_;
  std::vector<int> num_measurements_;
  std::vector<Measurement> history_;
  // MaxMeanRate() cache: a node's mean can fall, so a fall marks it stale.
  mutable double max_mean_rate_ = 0.0;
  mutable bool max_stale_ = false;
  int max_measurements_ = 0;
};

// The size of a network input: planes of width x height (SearchState::WriteNetworkInput).
struct NetworkInputShape {
  int width = 0;
  int height = 0;
  int planes = SearchState::kNumPlanes;  // SearchState::WritesPlanes(planes)
  int size() const { return width * height * planes; }
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_SEARCH_STATE_H_
