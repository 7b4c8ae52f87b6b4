#include "models/estimate/poisson_profile.h"

#include <algorithm>
#include <cmath>

namespace radsearch {
namespace {

// d log L / d mu (decreasing in mu) and, through `curvature`, its derivative.
double Slope(const std::vector<NodeTotals>& nodes, const double* gains, double b, double mu,
             double* curvature) {
  double s = 0.0;
  double c = 0.0;
  for (size_t j = 0; j < nodes.size(); ++j) {
    const double g = gains[j];
    if (g == 0.0) continue;
    const double lambda = b + mu * g;
    s += nodes[j].counts * g / lambda - nodes[j].dwell * g;
    c -= nodes[j].counts * g * g / (lambda * lambda);
  }
  *curvature = c;
  return s;
}

}  // namespace

double PoissonLogLikelihood(const std::vector<NodeTotals>& nodes, const double* gains,
                            double background, double mu) {
  double ll = 0.0;
  for (size_t j = 0; j < nodes.size(); ++j) {
    const double lambda = background + mu * gains[j];
    ll += nodes[j].counts * std::log(lambda) - nodes[j].dwell * lambda;
  }
  return ll;
}

double IntensityInformation(const std::vector<NodeTotals>& nodes, const double* gains,
                            double background, double mu) {
  double curvature = 0.0;
  Slope(nodes, gains, background, mu, &curvature);
  return -curvature;
}

double BestIntensity(const std::vector<NodeTotals>& nodes, const double* gains, double background,
                     double max_intensity) {
  double curvature = 0.0;
  if (Slope(nodes, gains, background, max_intensity, &curvature) > 0.0) return max_intensity;
  // Start from the moment estimate of the node with the largest gain.
  double mu = 0.5 * max_intensity;
  double best_gain = 0.0;
  for (size_t j = 0; j < nodes.size(); ++j) {
    if (gains[j] > best_gain && nodes[j].dwell > 0.0) {
      best_gain = gains[j];
      mu = std::clamp((nodes[j].counts / nodes[j].dwell - background) / gains[j], 1e-3,
                      max_intensity);
    }
  }
  return BestIntensityFrom(nodes, gains, background, max_intensity, mu, 1e-9);
}

double BestIntensityFrom(const std::vector<NodeTotals>& nodes, const double* gains,
                         double background, double max_intensity, double start, double rel_tol) {
  double curvature = 0.0;
  if (Slope(nodes, gains, background, 0.0, &curvature) <= 0.0) return 0.0;
  double lo = 0.0;
  double hi = max_intensity;
  double mu = std::clamp(start, 1e-3, hi);
  for (int iter = 0; iter < 60; ++iter) {
    const double s = Slope(nodes, gains, background, mu, &curvature);
    if (s > 0.0) {
      lo = mu;
    } else {
      hi = mu;
    }
    double next = (curvature < 0.0) ? mu - s / curvature : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - mu) <= rel_tol * std::max(1.0, mu)) return next;
    mu = next;
  }
  return mu;
}

}  // namespace radsearch
