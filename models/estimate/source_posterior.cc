#include "models/estimate/source_posterior.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "models/sim/radiation_field.h"

namespace radsearch {

SourcePosterior::SourcePosterior(const Area& area, const SourcePosteriorOptions& options)
    : area_(area), options_(options), levels_(std::max(1, options.intensity_levels)) {
  const double h = options_.spacing;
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
  const double lo = std::log(options_.min_intensity_cps);
  const double hi = std::log(options_.max_intensity_cps);
  for (int k = 0; k < levels_; ++k) {
    const double li = levels_ == 1 ? lo : lo + (hi - lo) * k / (levels_ - 1);
    intensities_.push_back(static_cast<float>(std::exp(li)));
  }
  log_post_.setZero(levels_, num_positions());
  gains_.resize(static_cast<size_t>(area.num_nodes()));
}

const std::vector<float>& SourcePosterior::Gains(Cell node) const {
  auto& slot = gains_[area_.Index(node)];
  if (!slot) {
    slot = std::make_unique<std::vector<float>>(positions_.size());
    for (size_t i = 0; i < positions_.size(); ++i) {
      (*slot)[i] = static_cast<float>(InverseSquareGain(area_, node, positions_[i]));
    }
  }
  return *slot;
}

void SourcePosterior::Observe(const Measurement& m) {
  const std::vector<float>& g = Gains(m.position);
  const float b = static_cast<float>(options_.background_cps);
  const float t = static_cast<float>(m.dwell_seconds);
  const float y = static_cast<float>(m.counts);
  const int np = num_positions();
  // Relative to background-only, log P(m | h) is y log(1 + I g / b) - t I g: zero where
  // the wall blocks (g = 0), so only the unblocked part changes; the common factor cancels.
  // As a levels x positions outer product the work is one vectorised pass.
  const Eigen::Map<const Eigen::VectorXf> intensity(intensities_.data(), levels_);
  const Eigen::Map<const Eigen::RowVectorXf> gain(g.data(), np);
  Eigen::ArrayXXf& lp = log_post_;
  // The outer product is needed only here: a per-thread buffer, not a per-posterior one
  // (a planner holds many posteriors).
  thread_local Eigen::ArrayXXf scratch;
  scratch.resize(levels_, np);
  scratch.matrix().noalias() = intensity * gain;  // I g
  lp += y * (scratch * (1.0f / b)).log1p() - t * scratch;
  dirty_ = true;
}

void SourcePosterior::Normalize() const {
  if (!dirty_) return;
  const int np = num_positions();
  Eigen::ArrayXXf& p = post_;
  p = (log_post_ - log_post_.maxCoeff())
          .exp();  // Unnormalised; the masses below are divided by the total.
  const Eigen::RowVectorXf mass = p.colwise().sum();
  const double scale = 1.0 / mass.cast<double>().sum();
  node_mass_.assign(static_cast<size_t>(area_.num_nodes()), 0.0);
  position_mass_.resize(np);
  for (int i = 0; i < np; ++i) {
    position_mass_[i] = mass[i] * scale;
    node_mass_[position_node_[i]] += position_mass_[i];
  }
  post_scale_ = scale;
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
    m1_[i] = s1[i] * post_scale_;
    m2_[i] = s2[i] * post_scale_;
  }
  moments_ready_ = true;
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
  // The posterior summed over each node's positions, per intensity level.
  Eigen::ArrayXXf by_node = Eigen::ArrayXXf::Zero(levels_, nodes);
  for (int i = 0; i < num_positions(); ++i) by_node.col(position_node_[i]) += post_.col(i);
  node_intensity_mean_.assign(static_cast<size_t>(nodes), 0.0);
  node_intensity_var_.assign(static_cast<size_t>(nodes), 0.0);
  for (int j = 0; j < nodes; ++j) {
    double w = 0.0;
    double s1 = 0.0;
    double s2 = 0.0;
    for (int k = 0; k < levels_; ++k) {
      const double p = by_node(k, j);
      const double in = intensities_[static_cast<size_t>(k)];
      w += p;
      s1 += p * in;
      s2 += p * in * in;
    }
    if (w <= 0.0) continue;
    const double mean = s1 / w;
    node_intensity_mean_[static_cast<size_t>(j)] = mean;
    node_intensity_var_[static_cast<size_t>(j)] = std::max(0.0, s2 / w - mean * mean);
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
