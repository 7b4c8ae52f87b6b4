#include "models/estimate/source_posterior.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "models/sim/radiation_field.h"

namespace radsearch {
namespace {

// How far log b may move from its prior's centre, in the prior's standard deviations: the
// likelihood's quadratic form is not to be trusted further out.
constexpr float kBackgroundReach = 3.0f;
// Newton steps toward each hypothesis's most likely log b.
constexpr int kBackgroundNewtonSteps = 3;
// Newton steps of the joint fit of intensity and b at a position the closed form holds.
constexpr int kJointNewtonSteps = 6;

}  // namespace

SourcePosterior::SourcePosterior(const Area& area, const SourcePosteriorOptions& options)
    : area_(area), options_(options), levels_(std::max(1, options.intensity_levels)) {
  const double h = EffectiveSpacing(area, options);
  spacing_ = h;
  const int nx = static_cast<int>(std::ceil(area.width() / h - 1e-9));
  const int ny = static_cast<int>(std::ceil(area.height() / h - 1e-9));
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const Point p{-0.5 + (ix + 0.5) * h, -0.5 + (iy + 0.5) * h};
      const Cell node = NearestNode(p);
      if (!area.IsFree(node)) continue;
      positions_.push_back(p);
      position_node_.push_back(area.Index(node));
    }
  }
  node_share_.assign(static_cast<size_t>(area.num_nodes()), 0.0);
  for (const int j : position_node_) node_share_[static_cast<size_t>(j)] += 1.0;
  for (double& share : node_share_) share = share > 0.0 ? 1.0 / share : 0.0;
  const double lo = std::log(options_.min_intensity_cps);
  const double hi = std::log(options_.max_intensity_cps);
  for (int k = 0; k < levels_; ++k) {
    const double li = levels_ == 1 ? lo : lo + (hi - lo) * k / (levels_ - 1);
    intensities_.push_back(static_cast<float>(std::exp(li)));
  }
  level_step_ = levels_ > 1 ? (hi - lo) / (levels_ - 1) : 0.0;
  log_post_.resize(levels_, num_positions());
  for (int k = 0; k < levels_; ++k) {
    // The log prior, relative to the top level's (or the knee's).
    const double knee = options_.intensity_prior_knee_cps > 0.0 ? options_.intensity_prior_knee_cps
                                                                : intensities_.back();
    const double above = std::log(intensities_[k] / knee);
    log_post_.row(k).setConstant(
        static_cast<float>(above <= 0.0 ? options_.intensity_prior_power * above
                                        : -options_.intensity_prior_tail_power * above));
  }
  seen_counts_.setZero(num_positions());
  exposure_.setZero(num_positions());
  seen_time_.setZero(num_positions());
  if (options_.background_uncertainty > 0.0) {
    inverse_rate_sum_.setZero(levels_, num_positions());
    s2_.setZero(levels_, num_positions());
  }
  // Where b is known these stay as they are; Normalize updates them where it is not.
  background_mean_ = options_.background_cps;
  node_background_.assign(static_cast<size_t>(area.num_nodes()), options_.background_cps);
  const size_t row_bytes = std::max<size_t>(1, positions_.size() * sizeof(float));
  gains_.Reset(std::max<size_t>(2, static_cast<size_t>(options.max_gain_bytes) / row_bytes));
}

double SourcePosterior::EffectiveSpacing(const Area& area, const SourcePosteriorOptions& options) {
  const auto count = [&](double h) {
    return std::ceil(area.width() / h - 1e-9) * std::ceil(area.height() / h - 1e-9);
  };
  double h = options.spacing;
  if (options.max_positions <= 0 || count(h) <= options.max_positions) return h;
  for (int k = static_cast<int>(std::floor(1.0 / h + 1e-9)); k >= 1; --k) {
    h = 1.0 / k;
    if (count(h) <= options.max_positions) break;
  }
  return std::max(h, options.spacing);
}

namespace {

// The bytes of a posterior with `np` positions and `levels` levels on an area of `nodes`
// nodes, `rows` gain rows cached and `measurements` kept (with an uncertain background).
std::int64_t PosteriorBytes(std::int64_t np, std::int64_t levels, std::int64_t nodes,
                            bool uncertain, std::int64_t rows, std::int64_t measurements) {
  const std::int64_t grids = levels * np * (uncertain ? 4 : 2);  // log_post_, post_ (S1, S2).
  // Per position: the point, its node, Y, A, T, the mass and two moments, the closed form's
  // index and fit (at most one per position); per node: five vectors of doubles.
  return grids * 4 + np * (16 + 4 + 3 * 4 + 3 * 8 + 4 + 16) + nodes * (5 * 8 + 8) + rows * np * 4 +
         (uncertain ? measurements * static_cast<std::int64_t>(sizeof(Measurement)) : 0);
}

}  // namespace

std::int64_t SourcePosterior::MemoryBytes() const {
  return PosteriorBytes(
      num_positions(), levels_, area_.num_nodes(), options_.background_uncertainty > 0.0,
      static_cast<std::int64_t>(gains_.size()), static_cast<std::int64_t>(history_.capacity()));
}

std::int64_t SourcePosterior::MostBytes(const Area& area, const SourcePosteriorOptions& options,
                                        int measurements) {
  const double h = EffectiveSpacing(area, options);
  const std::int64_t np = static_cast<std::int64_t>(std::ceil(area.width() / h - 1e-9) *
                                                    std::ceil(area.height() / h - 1e-9));
  const std::int64_t row_cap =
      std::max<std::int64_t>(2, options.max_gain_bytes / std::max<std::int64_t>(1, np * 4));
  // One row per detector node measured at, the latest row_cap of them.
  const std::int64_t rows = std::min<std::int64_t>(
      {row_cap, std::int64_t{std::max(1, measurements)}, std::int64_t{area.num_nodes()}});
  // A vector's capacity at most doubles past its size.
  return PosteriorBytes(np, std::max(1, options.intensity_levels), area.num_nodes(),
                        options.background_uncertainty > 0.0, rows, 2 * std::int64_t{measurements});
}

const std::vector<float>& SourcePosterior::Gains(Cell node) const {
  return gains_.Get(area_.Index(node), [&] {
    std::vector<float> row(positions_.size());
    for (size_t i = 0; i < positions_.size(); ++i) {
      row[i] = static_cast<float>(InverseSquareGain(area_, node, positions_[i]));
    }
    return row;
  });
}

void SourcePosterior::NodeMeanGains(Cell detector, std::vector<double>* out) const {
  const std::vector<float>& g = Gains(detector);
  out->assign(static_cast<size_t>(area_.num_nodes()), 0.0);
  for (size_t i = 0; i < g.size(); ++i) (*out)[static_cast<size_t>(position_node_[i])] += g[i];
  for (size_t j = 0; j < out->size(); ++j) (*out)[j] *= node_share_[j];
}

void SourcePosterior::Observe(const Measurement& m) {
  const std::vector<float>& g = Gains(m.position);
  const float b = static_cast<float>(options_.background_cps);
  const float t = static_cast<float>(m.dwell_seconds);
  const float y = static_cast<float>(m.counts);
  const int np = num_positions();
  // Relative to background-only, log P(m | h) is y log(1 + I g / b) - t I g: zero where
  // the wall blocks (g = 0), so only the unblocked part changes; the common factor cancels.
  // As a levels x positions outer product the work is vectorised.
  const Eigen::Map<const Eigen::VectorXf> intensity(intensities_.data(), levels_);
  const Eigen::Map<const Eigen::RowVectorXf> gain(g.data(), np);
  // The product goes through a per-thread buffer, not a per-posterior one (a planner holds
  // many posteriors), in blocks of positions that stay in the first-level cache.
  constexpr int kBlock = 256;
  thread_local Eigen::ArrayXXf scratch;
  for (int first = 0; first < np; first += kBlock) {
    const int n = std::min(kBlock, np - first);
    scratch.resize(levels_, n);
    scratch.matrix().noalias() = intensity * gain.segment(first, n);  // I g
    // log(1 + x) in place of log1p(x) spares log1p's division; rounding 1 + x costs at
    // most 6e-8 nats per count, far below anything the posterior resolves.
    log_post_.middleCols(first, n) += y * (1.0f + scratch * (1.0f / b)).log() - t * scratch;
    if (options_.background_uncertainty > 0.0) {  // S1 and S2 (see the class comment).
      thread_local Eigen::ArrayXXf inverse;
      inverse = (b + scratch).inverse();  // 1 / lambda0
      inverse_rate_sum_.middleCols(first, n) += y * inverse;
      s2_.middleCols(first, n) += y * inverse.square();
    }
  }
  if (options_.background_uncertainty > 0.0) {
    dwell_sum_ += m.dwell_seconds;
    history_.push_back(m);
  }
  if (options_.narrow_peaks) {  // The closed form's statistics.
    const Eigen::Map<const Eigen::ArrayXf> g_array(g.data(), np);
    exposure_ += t * g_array;
    seen_counts_ += (g_array > 0.0f).select(Eigen::ArrayXf::Constant(np, y), 0.0f);
    seen_time_ += (g_array > 0.0f).select(Eigen::ArrayXf::Constant(np, t), 0.0f);
  }
  dirty_ = true;
}

void SourcePosterior::NarrowPeaks(const Eigen::ArrayXXf& log_post) const {
  NarrowFit& f = narrow_;
  f.which.clear();
  for (auto* v : {&f.log_mass, &f.mean, &f.second}) v->clear();
  if (!options_.narrow_peaks || levels_ < 4) return;
  for (auto* v : {&f.log_mass, &f.mean, &f.second}) v->reserve(num_positions());
  f.which.reserve(static_cast<size_t>(num_positions()));
  // All positions at once in float arrays (vectorised; the masses come out within a few
  // hundredths of a nat of double's).
  const int np = num_positions();
  const float h = static_cast<float>(level_step_);
  const float lo = static_cast<float>(std::log(options_.min_intensity_cps));
  const float hi = static_cast<float>(std::log(options_.max_intensity_cps));
  // Narrow: a standard deviation 1 / sqrt(Y') of at most half a step.
  const float min_shape = std::max(10.0f, 4.0f / (h * h));
  const Eigen::ArrayXf& y = seen_counts_;
  const Eigen::ArrayXf& a = exposure_;
  // Y' is about the counts above the background, Y - b T: the anchor s0 = log((Y - b T) / A)
  // and the first of the four levels about it.
  thread_local Eigen::ArrayXf excess, log_a, anchor, first, t, level[4];
  excess = y - static_cast<float>(options_.background_cps) * seen_time_;
  log_a = a.max(1e-30f).log();
  anchor = excess.max(1.0f).log() - log_a;
  const Eigen::ArrayXf from_lo = (anchor - lo) * (1.0f / h);
  first = (from_lo.floor() - 1.0f).max(0.0f).min(levels_ - 4.0f);
  t = from_lo - first;  // In [1, 3] where fitted.
  for (auto& l : level) l.resize(np);
  for (int i = 0; i < np; ++i) {
    const float* column = log_post.col(i).data() + static_cast<int>(first[i]);
    for (int j = 0; j < 4; ++j) level[j][i] = column[j];
  }
  // M = log L - Y s + A e^s at the four levels (in place), then its value and slope at
  // the anchor from the cubic through them (M's curvature, from the measurements where the
  // background is comparable to the source's counts, is too large for a line between two
  // levels).
  const Eigen::ArrayXf base_log = lo + first * h;
  const Eigen::ArrayXf base = base_log.exp();
  for (int j = 0; j < 4; ++j) {
    level[j] += a * base * static_cast<float>(std::exp(j * h)) - y * (base_log + j * h);
  }
  const auto& m = level;
  const Eigen::ArrayXf t1 = t - 1.0f, t2 = t - 2.0f, t3 = t - 3.0f;
  const Eigen::ArrayXf m0 = (1.0f / 6.0f) * (-m[0] * t1 * t2 * t3 + 3.0f * m[1] * t * t2 * t3 -
                                             3.0f * m[2] * t * t1 * t3 + m[3] * t * t1 * t2);
  Eigen::ArrayXf slope =
      (1.0f / 6.0f) *
      (-m[0] * (t2 * t3 + t1 * t3 + t1 * t2) + 3.0f * m[1] * (t2 * t3 + t * t3 + t * t2) -
       3.0f * m[2] * (t1 * t3 + t * t3 + t * t1) + m[3] * (t1 * t2 + t * t2 + t * t1));
  slope *= 1.0f / h;
  const Eigen::ArrayXf shape = (y + slope).max(min_shape);
  const Eigen::ArrayXf log_shape = shape.log();
  // log Gamma(Y') by Stirling's series to 1 / (12 Y') (Y' >= 10: error below 1e-5).
  const Eigen::ArrayXf log_mass = m0 - slope * anchor + (shape - 0.5f) * log_shape - shape +
                                  static_cast<float>(0.5 * std::log(2.0 * M_PI)) +
                                  (1.0f / 12.0f) * shape.inverse() - shape * log_a - std::log(h);
  // Where it applies: narrow, the anchor inside the grid, peaking within half a step of it
  // (so that M is linear enough there) and 4 standard deviations inside the levels' range
  // (each level stands for a step about it).
  const Eigen::ArrayXf centre = log_shape - log_a;
  const Eigen::ArrayXf reach = 4.0f * shape.rsqrt();
  // The intensity given the position is Gamma(Y', A): its first two moments.
  const Eigen::ArrayXf mean = shape / a.max(1e-30f);
  const Eigen::ArrayXf second = mean * (mean + a.max(1e-30f).inverse());
  for (int i = 0; i < np; ++i) {
    if (a[i] > 0.0f && from_lo[i] >= 1.0f && from_lo[i] <= levels_ - 2.0f &&
        y[i] + slope[i] >= min_shape && std::fabs(centre[i] - anchor[i]) <= 0.5f * h &&
        centre[i] - reach[i] >= lo - 0.5f * h && centre[i] + reach[i] <= hi + 0.5f * h) {
      f.which.push_back(i);
      f.log_mass.push_back(log_mass[i]);
      f.mean.push_back(mean[i]);
      f.second.push_back(second[i]);
    }
  }
}

void SourcePosterior::Normalize() const {
  if (!dirty_) return;
  const int np = num_positions();
  Eigen::ArrayXXf& p = post_;
  const bool uncertain = options_.background_uncertainty > 0.0;
  // With an uncertain background: per hypothesis, log b's most likely shift beta (the
  // likelihood taken quadratic in it; see the class comment) and the log posterior with b
  // integrated out. Per thread, as a planner holds many posteriors.
  thread_local Eigen::ArrayXXf e, marginal;             // e = exp(beta)
  float top = -std::numeric_limits<float>::infinity();  // The largest log mass.
  if (uncertain) {
    const float b0 = static_cast<float>(options_.background_cps);
    const float u = static_cast<float>(options_.background_uncertainty);
    const float prior = 1.0f / (u * u);                            // beta's prior precision.
    const float background = b0 * static_cast<float>(dwell_sum_);  // T b0
    e.resize(levels_, np);
    marginal.resize(levels_, np);
    // In blocks of positions whose temporaries stay in the cache: every step below is
    // elementwise, so the blocks give the same figures as one pass over the whole grid.
    constexpr int kBlock = 128;
    thread_local Eigen::ArrayXXf h1, h2, beta, curvature;
    for (int first = 0; first < np; first += kBlock) {
      const int n = std::min(kBlock, np - first);
      auto eb = e.middleCols(first, n);
      h1 = b0 * inverse_rate_sum_.middleCols(first, n);
      h2 = (h1 - b0 * b0 * s2_.middleCols(first, n)).max(0.0f) - prior;  // Log term, prior.
      beta.setZero(levels_, n);
      eb.setOnes();
      for (int step = 0; step < kBackgroundNewtonSteps; ++step) {
        curvature = (h2 - background * eb).min(-prior);
        beta = (beta - (h1 + h2 * beta - background * eb) / curvature)
                   .max(-kBackgroundReach * u)
                   .min(kBackgroundReach * u);
        eb = beta.exp();
      }
      curvature = (h2 - background * eb).min(-prior);
      auto block = marginal.middleCols(first, n);
      block = log_post_.middleCols(first, n) + h1 * beta + 0.5f * h2 * beta.square() -
              background * (eb - 1.0f) - 0.5f * (curvature * (-1.0f / prior)).log();
      top = std::max(top, block.maxCoeff());
    }
  } else {
    top = log_post_.maxCoeff();
  }
  const Eigen::ArrayXXf& log_post = uncertain ? marginal : log_post_;
  p = (log_post - top).exp();  // Unnormalised; the masses below are divided by the total.
  // Column sums as a vector-matrix product (vectorised; colwise().sum() is not).
  const Eigen::RowVectorXf sums = Eigen::RowVectorXf::Ones(levels_) * p.matrix();
  NarrowPeaks(log_post);
  // Each position's mass in units of post_'s columns: their sums, or the closed form's.
  Eigen::ArrayXd weight = sums.transpose().cast<double>();
  grid_scale_ = 1.0;
  narrow_of_.assign(static_cast<size_t>(np), -1);
  const int n = static_cast<int>(narrow_.which.size());
  if (n > 0) {
    const Eigen::Map<const Eigen::ArrayXf> log_mass(narrow_.log_mass.data(), n);
    // Relative to the better of the closed forms' best and the grid's (at most top plus
    // the log of the number of levels).
    const double best = std::max(static_cast<double>(log_mass.maxCoeff()),
                                 static_cast<double>(top) + std::log(static_cast<double>(levels_)));
    grid_scale_ = std::exp(static_cast<double>(top) - best);
    weight *= grid_scale_;
    const Eigen::ArrayXf narrow_weight = (log_mass - static_cast<float>(best)).exp();
    for (int c = 0; c < n; ++c) {
      const int i = narrow_.which[static_cast<size_t>(c)];
      narrow_of_[static_cast<size_t>(i)] = c;
      weight[i] = narrow_weight[c];
    }
  }
  const double scale = 1.0 / weight.sum();
  node_mass_.assign(static_cast<size_t>(area_.num_nodes()), 0.0);
  position_mass_.resize(np);
  for (int i = 0; i < np; ++i) {
    position_mass_[i] = weight[i] * scale;
    node_mass_[position_node_[i]] += position_mass_[i];
  }
  grid_scale_ *= scale;
  if (uncertain) {
    // Per position, b's mean over its levels by their grid weights, then over the positions
    // of each node and of the area by their masses. Where the closed form holds a position's
    // mass, the levels each miss its intensity by up to half a step, and b makes up for the
    // miss near the source: there b comes from a fit of intensity and b together, once per
    // node at its heaviest such position.
    const Eigen::RowVectorXf shifted = Eigen::RowVectorXf::Ones(levels_) * (p * e).matrix();
    thread_local std::vector<int> heaviest;  // Per node: its heaviest closed-form position.
    heaviest.assign(static_cast<size_t>(area_.num_nodes()), -1);
    for (size_t c = 0; c < narrow_.which.size(); ++c) {
      const int i = narrow_.which[c];
      int& h = heaviest[static_cast<size_t>(position_node_[i])];
      if (h < 0 || position_mass_[i] > position_mass_[narrow_.which[static_cast<size_t>(h)]]) {
        h = static_cast<int>(c);
      }
    }
    thread_local std::vector<double> fitted;  // Per node: b / b0 from the fit; < 0: not yet.
    fitted.assign(static_cast<size_t>(area_.num_nodes()), -1.0);
    background_mean_ = 0.0;
    std::fill(node_background_.begin(), node_background_.end(), 0.0);
    for (int i = 0; i < np; ++i) {
      if (position_mass_[i] == 0.0) continue;
      float level_mean = 0.0f;
      if (narrow_of_[static_cast<size_t>(i)] >= 0) {
        const size_t j = static_cast<size_t>(position_node_[i]);
        if (fitted[j] < 0.0) {
          const size_t c = static_cast<size_t>(heaviest[j]);
          fitted[j] = FitBackground(narrow_.which[c], narrow_.mean[c]) / options_.background_cps;
        }
        level_mean = static_cast<float>(fitted[j]);
      } else if (sums[i] > 0.0f) {
        level_mean = shifted[i] / sums[i];
      }
      const double b = position_mass_[i] * options_.background_cps * level_mean;
      background_mean_ += b;
      node_background_[position_node_[i]] += b;
    }
    for (size_t j = 0; j < node_background_.size(); ++j) {
      node_background_[j] =
          node_mass_[j] > 0.0 ? node_background_[j] / node_mass_[j] : options_.background_cps;
    }
  }
  moments_ready_ = false;
  node_moments_ready_ = false;
  dirty_ = false;
}

void SourcePosterior::Moments() const {
  Normalize();
  if (moments_ready_) return;
  const int np = num_positions();
  const auto p = post_.matrix();
  const Eigen::Map<const Eigen::VectorXf> intensity(intensities_.data(), levels_);
  const Eigen::RowVectorXf s1 = intensity.transpose() * p;
  const Eigen::RowVectorXf s2 = intensity.array().square().matrix().transpose() * p;
  m1_.resize(np);
  m2_.resize(np);
  for (int i = 0; i < np; ++i) {
    if (const int c = narrow_of_[static_cast<size_t>(i)]; c >= 0) {
      m1_[i] = position_mass_[i] * narrow_.mean[c];
      m2_[i] = position_mass_[i] * narrow_.second[c];
    } else {
      m1_[i] = s1[i] * grid_scale_;
      m2_[i] = s2[i] * grid_scale_;
    }
  }
  moments_ready_ = true;
}

double SourcePosterior::FitBackground(int position, double intensity) const {
  const double b0 = options_.background_cps;
  const double prior = 1.0 / std::pow(options_.background_uncertainty, 2);
  const double reach = kBackgroundReach * options_.background_uncertainty;
  double s = std::log(intensity);        // log I
  double beta = 0.0;                     // log(b / b0)
  thread_local std::vector<float> gain;  // Per measurement (as the gain rows hold them).
  gain.resize(history_.size());
  for (size_t i = 0; i < history_.size(); ++i) {
    gain[i] = static_cast<float>(
        InverseSquareGain(area_, history_[i].position, positions_[static_cast<size_t>(position)]));
  }
  for (int step = 0; step < kJointNewtonSteps; ++step) {
    const double b = b0 * std::exp(beta);
    const double source = std::exp(s);
    double fs = 0, fb = -beta * prior, fss = 0, fbb = -prior, fsb = 0;
    for (size_t i = 0; i < history_.size(); ++i) {
      const Measurement& m = history_[i];
      const double t = m.dwell_seconds;
      const double rate = source * gain[i];  // I g
      const double lambda = b + rate;
      const double excess = m.counts / lambda - t;
      const double curve = m.counts / (lambda * lambda);
      fs += excess * rate;
      fb += excess * b;
      fss += excess * rate - curve * rate * rate;
      fbb += excess * b - curve * b * b;
      fsb -= curve * rate * b;
    }
    // A Newton step where the Hessian is negative definite, else one along the gradient.
    const double det = fss * fbb - fsb * fsb;
    double ds = 0, db = 0;
    if (fss < 0 && det > 0) {
      ds = -(fbb * fs - fsb * fb) / det;
      db = -(fss * fb - fsb * fs) / det;
    } else {
      ds = fs / (std::fabs(fss) + 1.0);
      db = fb / (std::fabs(fbb) + prior);
    }
    s += std::clamp(ds, -0.5, 0.5);
    beta = std::clamp(beta + std::clamp(db, -0.5, 0.5), -reach, reach);
  }
  return b0 * std::exp(beta);
}

double SourcePosterior::BackgroundMean() const {
  Normalize();
  return background_mean_;
}

const std::vector<double>& SourcePosterior::NodeBackgroundMean() const {
  Normalize();
  return node_background_;
}

const std::vector<double>& SourcePosterior::NodeMass() const {
  Normalize();
  return node_mass_;
}

double SourcePosterior::MassWithin(Point point, double radius) const {
  Normalize();
  double mass = 0.0;
  for (int i = 0; i < num_positions(); ++i) {
    if (SquaredDistance(positions_[i], point) <= radius * radius) mass += position_mass_[i];
  }
  return mass;
}

SourceEstimate SourcePosterior::Estimate() const {
  Moments();
  double mx = 0, my = 0, mi = 0, sxx = 0, syy = 0, sii = 0;
  for (size_t i = 0; i < positions_.size(); ++i) {
    const double mass = position_mass_[i];
    mx += mass * positions_[i].x;
    my += mass * positions_[i].y;
    sxx += mass * positions_[i].x * positions_[i].x;
    syy += mass * positions_[i].y * positions_[i].y;
    mi += m1_[i];
    sii += m2_[i];
  }
  SourceEstimate e;
  e.position = {mx, my};
  e.intensity_cps = mi;
  e.sigma_x = std::sqrt(std::max(0.0, sxx - mx * mx));
  e.sigma_y = std::sqrt(std::max(0.0, syy - my * my));
  e.sigma_intensity = std::sqrt(std::max(0.0, sii - mi * mi));
  e.has_signal = std::hypot(e.sigma_x, e.sigma_y) < 1.0;
  return e;
}

void SourcePosterior::NodeMoments() const {
  Normalize();
  if (node_moments_ready_) return;
  const int nodes = area_.num_nodes();
  // The posterior summed over each node's positions, per intensity level; the closed
  // forms' positions apart.
  Eigen::ArrayXXf by_node = Eigen::ArrayXXf::Zero(levels_, nodes);
  for (int i = 0; i < num_positions(); ++i) {
    if (narrow_of_[static_cast<size_t>(i)] < 0) by_node.col(position_node_[i]) += post_.col(i);
  }
  std::vector<double> w(static_cast<size_t>(nodes), 0.0);
  std::vector<double> s1(static_cast<size_t>(nodes), 0.0);
  std::vector<double> s2(static_cast<size_t>(nodes), 0.0);
  for (int j = 0; j < nodes; ++j) {
    for (int k = 0; k < levels_; ++k) {
      const double p = by_node(k, j) * grid_scale_;
      const double in = intensities_[static_cast<size_t>(k)];
      w[j] += p;
      s1[j] += p * in;
      s2[j] += p * in * in;
    }
  }
  for (size_t c = 0; c < narrow_.which.size(); ++c) {
    const int i = narrow_.which[c];
    const size_t j = static_cast<size_t>(position_node_[i]);
    const double mass = position_mass_[i];
    w[j] += mass;
    s1[j] += mass * narrow_.mean[c];
    s2[j] += mass * narrow_.second[c];
  }
  node_intensity_mean_.assign(static_cast<size_t>(nodes), 0.0);
  node_intensity_var_.assign(static_cast<size_t>(nodes), 0.0);
  for (size_t j = 0; j < static_cast<size_t>(nodes); ++j) {
    if (w[j] <= 0.0) continue;
    const double mean = s1[j] / w[j];
    node_intensity_mean_[j] = mean;
    node_intensity_var_[j] = std::max(0.0, s2[j] / w[j] - mean * mean);
  }
  node_moments_ready_ = true;
}

const std::vector<double>& SourcePosterior::NodeIntensityMean() const {
  NodeMoments();
  return node_intensity_mean_;
}

const std::vector<double>& SourcePosterior::NodeIntensityVariance() const {
  NodeMoments();
  return node_intensity_var_;
}

}  // namespace radsearch
