#include "models/estimate/ml_estimator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "models/estimate/poisson_profile.h"
#include "models/sim/radiation_field.h"

namespace radsearch {
namespace {

class Likelihood {
 public:
  Likelihood(const Area& area, std::vector<NodeTotals> nodes, const MlEstimatorOptions& options)
      : area_(area), nodes_(std::move(nodes)), options_(options), gains_(nodes_.size()) {
    const double b = options_.background_cps;
    for (const NodeTotals& n : nodes_) {
      background_ll_ += n.counts * std::log(b) - n.dwell * b;
    }
  }

  double background_ll() const { return background_ll_; }

  // Profile log-likelihood at `p`: the best intensity and the log-likelihood there.
  // -infinity for positions off the area or inside a wall node.
  double Profile(Point p, double* intensity) {
    *intensity = 0.0;
    if (!area_.Contains(p) || !area_.IsFree(NearestNode(p))) {
      return -std::numeric_limits<double>::infinity();
    }
    for (size_t j = 0; j < nodes_.size(); ++j)
      gains_[j] = InverseSquareGain(area_, nodes_[j].node, p);
    const double b = options_.background_cps;
    // The likelihood is concave in the intensity: the best within the range is the
    // unbounded best clamped to it.
    const double mu = std::max(options_.min_intensity_cps,
                               BestIntensity(nodes_, gains_.data(), b, options_.max_intensity_cps));
    *intensity = mu;
    return PoissonLogLikelihood(nodes_, gains_.data(), b, mu);
  }

  const std::vector<NodeTotals>& nodes() const { return nodes_; }

 private:
  const Area& area_;
  std::vector<NodeTotals> nodes_;
  MlEstimatorOptions options_;
  std::vector<double> gains_;
  double background_ll_ = 0.0;
};

// Nelder-Mead over the position with the intensity profiled out.
Point Refine(Likelihood& lik, Point start, double step, double* best_ll) {
  std::array<Point, 3> simplex = {start, Point{start.x + step, start.y},
                                  Point{start.x, start.y + step}};
  std::array<double, 3> value{};
  double mu = 0.0;
  for (int i = 0; i < 3; ++i) value[i] = -lik.Profile(simplex[i], &mu);
  for (int iter = 0; iter < 200; ++iter) {
    std::array<int, 3> order = {0, 1, 2};
    std::sort(order.begin(), order.end(), [&](int a, int b) { return value[a] < value[b]; });
    const int best = order[0];
    const int mid = order[1];
    const int worst = order[2];
    const double size =
        std::abs(simplex[mid].x - simplex[best].x) + std::abs(simplex[mid].y - simplex[best].y) +
        std::abs(simplex[worst].x - simplex[best].x) + std::abs(simplex[worst].y - simplex[best].y);
    if (size < 1e-5) break;
    const Point c{0.5 * (simplex[best].x + simplex[mid].x),
                  0.5 * (simplex[best].y + simplex[mid].y)};
    auto along = [&](double t) {
      return Point{c.x + t * (simplex[worst].x - c.x), c.y + t * (simplex[worst].y - c.y)};
    };
    const Point reflected = along(-1.0);
    const double fr = -lik.Profile(reflected, &mu);
    if (fr < value[best]) {
      const Point expanded = along(-2.0);
      const double fe = -lik.Profile(expanded, &mu);
      if (fe < fr) {
        simplex[worst] = expanded;
        value[worst] = fe;
      } else {
        simplex[worst] = reflected;
        value[worst] = fr;
      }
    } else if (fr < value[mid]) {
      simplex[worst] = reflected;
      value[worst] = fr;
    } else {
      const Point contracted = along(0.5);
      const double fc = -lik.Profile(contracted, &mu);
      if (fc < value[worst]) {
        simplex[worst] = contracted;
        value[worst] = fc;
      } else {
        for (int i : {mid, worst}) {
          simplex[i] = {0.5 * (simplex[i].x + simplex[best].x),
                        0.5 * (simplex[i].y + simplex[best].y)};
          value[i] = -lik.Profile(simplex[i], &mu);
        }
      }
    }
  }
  const int best = static_cast<int>(std::min_element(value.begin(), value.end()) - value.begin());
  *best_ll = -value[best];
  return simplex[best];
}

// Standard errors of (x, y, I) from the expected Fisher information
// sum_j T_j grad(lambda_j) grad(lambda_j)^T / lambda_j.
void FisherErrors(const Area& area, const std::vector<NodeTotals>& nodes, double background,
                  SourceEstimate* est) {
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  const Point s = est->position;
  const double mu = est->intensity_cps;
  for (const NodeTotals& n : nodes) {
    const Point d = CenterOf(n.node);
    const double g = InverseSquareGain(area, n.node, s);
    Eigen::Vector3d grad(0.0, 0.0, g);
    const double d2 = SquaredDistance(d, s);
    if (g > 0.0 && d2 > kMinSquaredDistance) {
      // d(1/d^2)/dx_s = 2 (x_d - x_s) / d^4.
      grad(0) = mu * 2.0 * (d.x - s.x) * g * g;
      grad(1) = mu * 2.0 * (d.y - s.y) * g * g;
    }
    const double lambda = background + mu * g;
    info += n.dwell / lambda * grad * grad.transpose();
  }
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::FullPivLU<Eigen::Matrix3d> lu(info);
  if (!lu.isInvertible()) {
    est->sigma_x = est->sigma_y = est->sigma_intensity = inf;
    return;
  }
  const Eigen::Matrix3d cov = lu.inverse();
  auto sd = [inf](double v) { return v > 0.0 && std::isfinite(v) ? std::sqrt(v) : inf; };
  est->sigma_x = sd(cov(0, 0));
  est->sigma_y = sd(cov(1, 1));
  est->sigma_intensity = sd(cov(2, 2));
}

}  // namespace

absl::StatusOr<SourceEstimate> EstimateSource(const Area& area,
                                              const std::vector<Measurement>& measurements,
                                              const MlEstimatorOptions& options) {
  if (measurements.empty()) return absl::InvalidArgumentError("no measurements to estimate from");
  if (!(options.grid_spacing > 0.0) || options.grid_spacing > 0.1) {
    return absl::InvalidArgumentError("grid_spacing must be in (0, 0.1] metres");
  }
  if (!(options.min_intensity_cps >= 0.0 && options.min_intensity_cps < options.max_intensity_cps &&
        std::isfinite(options.max_intensity_cps))) {
    return absl::InvalidArgumentError("the intensity range needs 0 <= min < max cps, finite");
  }
  if (!(options.background_cps > 0.0)) {
    return absl::InvalidArgumentError("background must be > 0 cps");
  }
  std::vector<NodeTotals> nodes;
  std::vector<int> slot(static_cast<size_t>(area.num_nodes()), -1);
  for (const Measurement& m : measurements) {
    if (!area.IsFree(m.position)) {
      return absl::InvalidArgumentError("a measurement lies off the area or on a wall");
    }
    int& k = slot[area.Index(m.position)];
    if (k < 0) {
      k = static_cast<int>(nodes.size());
      nodes.push_back({m.position, 0.0, 0.0});
    }
    nodes[k].counts += m.counts;
    nodes[k].dwell += m.dwell_seconds;
  }
  Likelihood lik(area, std::move(nodes), options);

  const double h = options.grid_spacing;
  Point best{0.0, 0.0};
  double best_ll = -std::numeric_limits<double>::infinity();
  double mu = 0.0;
  const int nx = static_cast<int>(std::ceil(area.width() / h));
  const int ny = static_cast<int>(std::ceil(area.height() / h));
  // The grid's index range: all of it, or the window's (grid point i lies at -0.5 + (i + 0.5) h).
  int x0 = 0, x1 = nx, y0 = 0, y1 = ny;
  if (options.window_center) {
    const double r = std::max(options.window_radius, h);
    auto first = [h](double lo) { return static_cast<int>(std::floor((lo + 0.5) / h)); };
    auto last = [h](double hi) { return static_cast<int>(std::ceil((hi + 0.5) / h)); };
    x0 = std::max(0, first(options.window_center->x - r));
    x1 = std::min(nx, last(options.window_center->x + r));
    y0 = std::max(0, first(options.window_center->y - r));
    y1 = std::min(ny, last(options.window_center->y + r));
  }
  for (int iy = y0; iy < y1; ++iy) {
    for (int ix = x0; ix < x1; ++ix) {
      const Point p{-0.5 + (ix + 0.5) * h, -0.5 + (iy + 0.5) * h};
      const double ll = lik.Profile(p, &mu);
      if (ll > best_ll) {
        best_ll = ll;
        best = p;
      }
    }
  }
  double refined_ll = best_ll;
  const Point refined = Refine(lik, best, 0.5 * h, &refined_ll);
  if (refined_ll > best_ll) {
    best = refined;
    best_ll = refined_ll;
  }
  SourceEstimate est;
  est.position = best;
  lik.Profile(best, &est.intensity_cps);
  est.log_likelihood_ratio = best_ll - lik.background_ll();
  est.has_signal =
      est.intensity_cps > 0.0 && est.log_likelihood_ratio >= options.min_log_likelihood_ratio;
  FisherErrors(area, lik.nodes(), options.background_cps, &est);
  return est;
}

}  // namespace radsearch
