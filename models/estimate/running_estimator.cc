#include "models/estimate/running_estimator.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "models/estimate/poisson_profile.h"
#include "models/sim/radiation_field.h"

namespace radsearch {

CandidateGrid::CandidateGrid(Area area)
    : area_(std::move(area)),
      nodes_(area_.FreeCells()),
      rows_(
          std::make_unique<std::atomic<const double*>[]>(static_cast<size_t>(area_.num_nodes()))) {
  for (int i = 0; i < area_.num_nodes(); ++i) rows_[i].store(nullptr);
}

const double* CandidateGrid::KernelFrom(Cell detector) const {
  static constexpr double kOffsets[4] = {-0.375, -0.125, 0.125, 0.375};
  const size_t i = static_cast<size_t>(area_.Index(detector));
  if (const double* row = rows_[i].load(std::memory_order_acquire)) return row;
  std::lock_guard<std::mutex> lock(mu_);
  if (rows_[i].load(std::memory_order_relaxed) == nullptr) {
    auto row = std::make_unique<double[]>(nodes_.size());
    for (size_t k = 0; k < nodes_.size(); ++k) {
      double sum = 0.0;
      for (const double dy : kOffsets) {
        for (const double dx : kOffsets) {
          sum += InverseSquareGain(area_, detector, {nodes_[k].x + dx, nodes_[k].y + dy});
        }
      }
      row[k] = sum / 16.0;
    }
    rows_[i].store(row.get(), std::memory_order_release);
    storage_.push_back(std::move(row));
  }
  return rows_[i].load(std::memory_order_relaxed);
}

RunningEstimate EstimateRunning(const CandidateGrid& grid, const SearchState& state,
                                const RunningEstimatorOptions& options, float* warm) {
  using Eigen::ArrayXd;
  RunningEstimate out;
  SourceEstimate& est = out.estimate;
  const double inf = std::numeric_limits<double>::infinity();
  est.sigma_x = est.sigma_y = est.sigma_intensity = inf;
  if (!state.started()) return out;

  const Area& area = grid.area();
  const double b = options.background_cps;
  const int n = grid.size();
  // The visited nodes' totals and kernel rows (a row holds k(v, c) for every candidate c,
  // so each pass below is one vectorised sweep over the candidates).
  thread_local std::vector<NodeTotals> nodes;
  using Row = Eigen::Map<const ArrayXd>;
  thread_local std::vector<Row> kernels;
  nodes.clear();
  double background_ll = 0.0;
  for (int i = 0; i < area.num_nodes(); ++i) {
    const Cell c = area.CellAt(i);
    if (state.MeasurementCount(c) == 0) continue;
    nodes.push_back({c, state.SumCounts(c), state.SumDwell(c)});
    background_ll += nodes.back().counts * std::log(b) - nodes.back().dwell * b;
  }
  kernels.clear();
  for (const NodeTotals& v : nodes) kernels.emplace_back(grid.KernelFrom(v.node), n);

  // The profile intensity of every candidate solves h(mu) = C with
  // h(mu) = sum_j M_j k_j / (b + mu k_j) (decreasing, convex) and C = sum_j T_j k_j. Newton
  // runs on 1 / h(mu) = 1 / C instead: 1 / h is increasing, concave and nearly linear in
  // mu (exactly linear with one visited node), so each step lands at or left of the root
  // and the next ones climb to it monotonically in a few steps. Candidates whose slope at 0
  // (h(0) - C) is not positive have mu = 0 (no source helps there).
  ArrayXd slope0 = ArrayXd::Zero(n);
  ArrayXd dwell_gain = ArrayXd::Zero(n);  // C
  for (size_t j = 0; j < nodes.size(); ++j) {
    slope0 += kernels[j] * (nodes[j].counts / b - nodes[j].dwell);
    dwell_gain += nodes[j].dwell * kernels[j];
  }
  dwell_gain = dwell_gain.max(1e-300);
  // Start from the last answer or else from the moment estimate (M / T - b) / k of the
  // visited node with the largest kernel.
  ArrayXd mu = ArrayXd::Constant(n, 1.0);
  ArrayXd largest = ArrayXd::Zero(n);
  for (size_t j = 0; j < nodes.size(); ++j) {
    const double excess = nodes[j].counts / nodes[j].dwell - b;
    const auto larger = kernels[j] > largest;
    mu = larger.select((excess / kernels[j]).max(1e-3).min(options.max_intensity_cps), mu);
    largest = larger.select(kernels[j], largest);
  }
  if (warm != nullptr) {
    for (int k = 0; k < n; ++k) {
      if (warm[k] > 0.0f) mu[k] = warm[k];
    }
  }
  const ArrayXd active = (slope0 > 0.0).cast<double>();
  ArrayXd slope(n), curvature(n), lambda(n), ratio(n), step(n), next(n);  // Reused each step.
  for (int iter = 0; iter < 100; ++iter) {
    slope.setZero();
    curvature.setZero();
    for (size_t j = 0; j < nodes.size(); ++j) {
      lambda = b + mu * kernels[j];
      ratio = kernels[j] / lambda;
      slope += nodes[j].counts * ratio - nodes[j].dwell * kernels[j];
      curvature -= nodes[j].counts * ratio.square();
    }
    // slope = h - C and curvature = h'; the step on 1 / h is -h (h - C) / (C h').
    step = (curvature < 0.0).select(-(slope + dwell_gain) * slope / (dwell_gain * curvature), 0.0);
    // A step may at most divide mu by 4 (it overshot from the right of the root).
    next = (mu + step).max(0.25 * mu).min(options.max_intensity_cps);
    // Converged to 1e-5 relative, or to 1e-3 cps for intensities far below background.
    const double change = (active * (next - mu).abs() / mu.max(100.0)).maxCoeff();
    mu.swap(next);
    if (change <= 1e-5) break;
  }
  mu = (slope0 > 0.0).select(mu, 0.0);
  if (warm != nullptr) {
    for (int k = 0; k < n; ++k) warm[k] = static_cast<float>(mu[k]);
  }
  ArrayXd ll = ArrayXd::Zero(n);
  for (size_t j = 0; j < nodes.size(); ++j) {
    lambda = b + mu * kernels[j];
    ll += nodes[j].counts * lambda.log() - nodes[j].dwell * lambda;
  }

  int best = 0;
  ll.maxCoeff(&best);
  const Cell map = grid.node(best);
  const Cell detector = state.position();
  double total = 0.0, at_detector = 0.0, sxx = 0.0, syy = 0.0;
  double local = 0.0, lx = 0.0, ly = 0.0;
  for (int k = 0; k < n; ++k) {
    const double w = std::exp(ll[k] - ll[best]);
    const Cell c = grid.node(k);
    total += w;
    if (c == detector) at_detector += w;
    sxx += w * (c.x - map.x) * (c.x - map.x);
    syy += w * (c.y - map.y) * (c.y - map.y);
    if (std::abs(c.x - map.x) <= 1 && std::abs(c.y - map.y) <= 1) {
      local += w;
      lx += w * c.x;
      ly += w * c.y;
    }
  }
  est.position = {lx / local, ly / local};
  est.intensity_cps = mu[best];
  est.log_likelihood_ratio = ll[best] - background_ll;
  est.has_signal = mu[best] > 0.0 && est.log_likelihood_ratio >= options.min_log_likelihood_ratio;
  static constexpr double kNodeSpread = 0.28867513459481287;  // 1 / sqrt(12) m
  est.sigma_x = std::max(std::sqrt(sxx / total), kNodeSpread);
  est.sigma_y = std::max(std::sqrt(syy / total), kNodeSpread);
  thread_local std::vector<double> gains;
  gains.resize(nodes.size());
  for (size_t j = 0; j < nodes.size(); ++j) gains[j] = kernels[j][best];
  const double info = IntensityInformation(nodes, gains.data(), b, mu[best]);
  if (info > 0.0) est.sigma_intensity = 1.0 / std::sqrt(info);
  if (est.has_signal) out.probability_at_detector = at_detector / total;
  return out;
}

}  // namespace radsearch
