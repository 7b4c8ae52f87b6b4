// A grid posterior over the source: position on a sub-node grid times intensity on a
// log-spaced grid, updated with the exact Poisson likelihood of each measurement.
#ifndef RADSEARCH_MODELS_ESTIMATE_SOURCE_POSTERIOR_H_
#define RADSEARCH_MODELS_ESTIMATE_SOURCE_POSTERIOR_H_

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/status.h"
#include "common/lru_cache.h"
#include "models/estimate/ml_estimator.h"
#include "models/sim/area.h"
#include "models/sim/search_state.h"

namespace radsearch {

struct SourcePosteriorOptions {
  double background_cps = 25.0;  // The background b, known, or the centre of its prior (below).
  // The standard deviation of a normal prior on log b about log background_cps, for a
  // background known only roughly (0.3: to within about 30 %); 0 = b known exactly. Where it
  // is above 0 each hypothesis's likelihood is integrated over b (see SourcePosterior).
  double background_uncertainty = 0.0;
  double spacing = 0.1;  // Position grid spacing in metres (a divisor of 1 works best).
  // At most this many grid positions over the area's bounding box (0 = no limit): a larger
  // area takes the finest spacing 1 / k m (k a whole number) coarser than `spacing` that
  // keeps within it, so that memory and time per measurement stay bounded at any size
  // (at the default: 0.1 m up to 18 x 18, 1/9 m on 20 x 20, 0.2 m on 32 x 32, 0.5 m on
  // 64 x 64; each per-position array then stays below 128 KiB, which malloc serves without
  // mapping fresh pages at every measurement).
  int max_positions = 32768;
  double min_intensity_cps = 10.0;
  double max_intensity_cps = 100000.0;
  int intensity_levels = 24;  // Log-spaced between min and max.
  // The prior weight of a level is proportional to I^intensity_prior_power: 0 = uniform over
  // the log-spaced levels (log-uniform in I), 1 = uniform in I. Above 0 it favours strong
  // sources. The positions' prior is uniform.
  double intensity_prior_power = 0.0;
  // Above this intensity (0 = none) the prior weight of a level falls as
  // I^-intensity_prior_tail_power instead: a range that reaches far past the sources a
  // search expects, so that no source is stronger than every hypothesis, without moving
  // the prior's bulk to them.
  double intensity_prior_knee_cps = 0.0;
  double intensity_prior_tail_power = 2.0;
  // Integrate each position's intensity in closed form where its likelihood is narrower
  // than the grid's step (see SourcePosterior); false = always the sum over the levels.
  bool narrow_peaks = true;
  // The gain rows of detector nodes cached at most, bytes (the most recently used; at
  // least two rows).
  std::int64_t max_gain_bytes = std::int64_t{2} << 20;
};

// Hypotheses h = (position p, intensity I) with a uniform prior over the free area (no
// position inside a wall node's square) and, over the log-intensity grid, one proportional to
// I^options.intensity_prior_power (uniform over the grid at the default 0). Observe(m) adds
// log P(m | h) = counts * log(t * lambda_h) - t * lambda_h (+ const) to every hypothesis,
// lambda_h = b + I * InverseSquareGain(area, m.position, p): one pass over the hypotheses
// per measurement, never a replay of the history. The geometric gains of a detector node
// are computed when the node is first needed and cached (the most recently used, within a
// bound). Not thread-safe.
//
// A position's mass is the sum of its levels' likelihoods times their prior, except where thousands
// of counts pin the intensity more finely than the grid's step (x 1.49 at the defaults): a sum over
// levels then samples the peak at an arbitrary point, a position whose best intensity falls on a
// level outweighs one whose falls between two by tens of nats, and the position bends to suit the
// grid. There (options.narrow_peaks) the intensity is integrated in closed form. With s = log I,
// the log of likelihood times prior is log L(s) = Y s - A e^s + M(s), where Y = the counts of the
// measurements with a line of sight to the position and A = their sum of t g (both kept per
// position, one pass per measurement like the levels): the first two terms are the source-only
// likelihood and M, what the background and the intensity prior add, is smooth in s. Taking M
// linear about an anchor s0 = log((Y - b T) / A) near the peak (T the dwell in Y; M's value and
// slope there from the cubic through the four levels around it, read off the levels' log L), the
// integral over s is exp(M(s0) - M' s0) Gamma(Y') / A^Y', Y' = Y + M', and the intensity given the
// position is Gamma(Y', A) distributed. It is used where the peak's standard deviation 1 / sqrt(Y')
// is at most half a step, the peak lies within half a step of the anchor and 4 standard deviations
// inside the grid's range; elsewhere the levels' sum is accurate.
//
// A background known only roughly (options.background_uncertainty u > 0): b = b0 e^beta with
// beta ~ N(0, u^2), integrated out per hypothesis. Its log-likelihood in beta is
// sum y log(b0 e^beta + s) - T b0 e^beta + const, s its source's counts rate at each
// measurement and T the total dwell. The second term is exact; the first, convex in beta, is
// taken quadratic about 0 from the sums S1 = sum y / lambda0 and S2 = sum y / lambda0^2
// (lambda0 = b0 + s, kept per hypothesis in the same pass as the likelihood): slope H1 =
// b0 S1, curvature H2 = H1 - b0^2 S2. A few Newton steps find the most likely beta*
// (within 3 u of 0), and the hypothesis's log mass gains the log-likelihood's rise there,
// less the prior's cost, less half the log of the curvature relative to the prior's
// (Laplace). Counts above b0 everywhere then raise b rather than rule out every position a
// wall hides.
class SourcePosterior {
 public:
  SourcePosterior(const Area& area, const SourcePosteriorOptions& options);

  void Observe(const Measurement& m);

  const Area& area() const { return area_; }
  const SourcePosteriorOptions& options() const { return options_; }
  // The position grid's spacing on `area` with `options` (see max_positions), metres.
  static double EffectiveSpacing(const Area& area, const SourcePosteriorOptions& options);
  double spacing() const { return spacing_; }
  // What the posterior holds, bytes (its grids, per-position sums, cached gain rows, at most
  // 2 MiB of them, and its record of measurements where the background is uncertain).
  std::int64_t MemoryBytes() const;
  // The most MemoryBytes() of a posterior on `area` with `options` after `measurements`
  // measurements, without building it.
  static std::int64_t MostBytes(const Area& area, const SourcePosteriorOptions& options,
                                int measurements);
  int num_positions() const { return static_cast<int>(positions_.size()); }
  int num_hypotheses() const { return num_positions() * levels_; }

  // Per node (Area::Index order): the gain from node `detector` averaged over the node's
  // grid positions, 0 for walls (from the detector's cached gain row).
  void NodeMeanGains(Cell detector, std::vector<double>* out) const;

  // Posterior probability that the source's nearest node is each node (row-major, like
  // Area::Index; 0 for walls).
  const std::vector<double>& NodeMass() const;

  // Posterior probability that the source lies within `radius` metres of `point`.
  double MassWithin(Point point, double radius) const;

  // Posterior mean and standard deviations of x, y and I (intensity moments over the
  // grid); has_signal when the position is pinned to within 1 m (sqrt(var x + var y)).
  SourceEstimate Estimate() const;

  // The posterior mean of the background b in cps: options.background_cps where it is known.
  // Each position's b is its levels' mean, except where the closed form holds its mass: the
  // levels there miss the intensity by up to half a step, which b would make up for, so b is
  // fitted with the intensity to every measurement (a few Newton steps, once per node).
  double BackgroundMean() const;
  // Per node j: the posterior mean of b given that the source's nearest node is j
  // (options.background_cps where b is known or j has no mass).
  const std::vector<double>& NodeBackgroundMean() const;

  // Per node j (Area::Index order): the posterior mean and variance of the intensity given
  // that the source's nearest node is j (0 where j has no mass). Cached until the next
  // Observe.
  const std::vector<double>& NodeIntensityMean() const;
  const std::vector<double>& NodeIntensityVariance() const;

 private:
  const std::vector<float>& Gains(Cell node) const;
  void Normalize() const;  // post_ (unnormalised), masses, narrow_.
  // narrow_: the positions the closed form applies to (see the class comment), its log
  // mass (in the levels' sum's units) and the intensity's moments, from the log posterior
  // `log_post` (log_post_, or with an uncertain background its integral over b).
  void NarrowPeaks(const Eigen::ArrayXXf& log_post) const;
  void Moments() const;  // m1_, m2_.
  // The most likely b at `position`, fitted with its intensity (from `intensity`) to every
  // measurement, with b's prior (an uncertain background only).
  double FitBackground(int position, double intensity) const;
  void NodeMoments() const;  // node_intensity_mean_, node_intensity_var_.

  Area area_;
  SourcePosteriorOptions options_;
  int levels_;
  std::vector<Point> positions_;
  std::vector<int> position_node_;  // Nearest node index of each position.
  std::vector<double> node_share_;  // Per node: 1 / its number of positions (0: none).
  std::vector<float> intensities_;  // The log-spaced grid, cps.
  // levels x positions. Eigen's own (aligned) storage: the vectorised sums then group
  // their terms the same way in every run, so equal seeds give equal searches.
  Eigen::ArrayXXf log_post_;
  double level_step_ = 0.0;  // Of log I between two levels.
  // Y per position (see the class comment; kept with options.narrow_peaks only).
  Eigen::ArrayXf seen_counts_;
  Eigen::ArrayXf exposure_;   // A per position.
  Eigen::ArrayXf seen_time_;  // T per position: the dwell of the measurements in Y.
  // With an uncertain background (levels x positions): S1 and S2, and the measurements'
  // total dwell T.
  Eigen::ArrayXXf inverse_rate_sum_, s2_;
  double dwell_sum_ = 0.0;
  std::vector<Measurement> history_;            // For FitBackground.
  mutable LruCache<std::vector<float>> gains_;  // Per detector node, the latest used.
  double spacing_ = 0.1;
  // The posterior, cached until the next Observe.
  mutable bool dirty_ = true;
  mutable Eigen::ArrayXXf post_;
  mutable double background_mean_ = 0.0;
  mutable std::vector<double> node_background_;
  mutable std::vector<double> node_mass_;
  mutable std::vector<double> position_mass_;
  mutable double grid_scale_ = 1.0;  // post_ * grid_scale_: normalised masses.
  // The positions `which` the closed form applies to, with their log mass, E[I], E[I^2].
  struct NarrowFit {
    std::vector<int> which;
    std::vector<float> log_mass, mean, second;
  };
  mutable NarrowFit narrow_;
  mutable std::vector<int> narrow_of_;  // Per position: its fit in narrow_, or -1.
  mutable bool moments_ready_ = false;
  mutable std::vector<double> m1_;  // Per position: sum_I P(p, I) I
  mutable std::vector<double> m2_;  // Per position: sum_I P(p, I) I^2
  mutable bool node_moments_ready_ = false;
  mutable std::vector<double> node_intensity_mean_;
  mutable std::vector<double> node_intensity_var_;
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_ESTIMATE_SOURCE_POSTERIOR_H_
