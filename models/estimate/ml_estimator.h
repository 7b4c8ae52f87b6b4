// Maximum-likelihood estimate of a source from a search's measurements (paper, eq. 6).
#ifndef RADSEARCH_MODELS_ESTIMATE_ML_ESTIMATOR_H_
#define RADSEARCH_MODELS_ESTIMATE_ML_ESTIMATOR_H_

#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "models/sim/area.h"
#include "models/sim/geometry.h"
#include "models/sim/search_state.h"

namespace radsearch {

struct SourceEstimate {
  Point position;              // Metres; meaningful only when has_signal.
  double intensity_cps = 0.0;  // The I of lambda = b + I / d^2.
  // Standard errors from the inverse Fisher information at the estimate; +infinity when
  // the measurements cannot pin a coordinate down.
  double sigma_x = 0.0;
  double sigma_y = 0.0;
  double sigma_intensity = 0.0;
  // False when the data are explained by background alone (the log-likelihood ratio of
  // the best source against no source is below the threshold); then the other fields
  // carry the best fit but say nothing.
  bool has_signal = false;
  double log_likelihood_ratio = 0.0;  // log L(best source) - log L(background only).
};

struct MlEstimatorOptions {
  // Known background rate b in counts per second.
  double background_cps = 25.0;
  // Spacing of the global grid over source positions, metres (at most 0.1).
  double grid_spacing = 0.1;
  // has_signal needs log L(source) - log L(background) at least this large. With the
  // best of ~10^4 positions tried, background-only data reach 3-6; 10 (about 4.5 sigma)
  // keeps false alarms rare (see the test).
  double min_log_likelihood_ratio = 10.0;
  // Bounds on the intensity searched, counts per second (0 <= min < max): where the source's
  // strength is known, a range ends the trade between its distance and its strength that the
  // counts of a few spots leave open.
  double min_intensity_cps = 0.0;
  double max_intensity_cps = 1e8;
  // Where set, the global search covers only the positions within `window_radius` metres (in x
  // and in y) of this node's centre: a fit that a caller needs only near a node, at a cost that
  // does not grow with the area. Unset: the whole area.
  std::optional<Cell> window_center;
  double window_radius = 1.5;
};

// The estimate over (x_s, y_s, I) maximising sum_i m_i log(t_i lambda_i) - t_i lambda_i,
// with lambda_i = b + I * InverseSquareGain(area, node_i, source) (walls block exactly as
// in the simulator). Global search over a grid of positions with I profiled out (a 1-D
// concave maximisation per position), then a Nelder-Mead refinement of the position.
// Fails on an empty measurement list. Thread-safe (no shared state).
absl::StatusOr<SourceEstimate> EstimateSource(const Area& area,
                                              const std::vector<Measurement>& measurements,
                                              const MlEstimatorOptions& options = {});

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_ESTIMATE_ML_ESTIMATOR_H_
