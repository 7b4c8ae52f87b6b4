#include "models/estimate/running_estimator.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "models/estimate/poisson_profile.h"
#include "models/sim/radiation_field.h"

namespace radsearch {

namespace {

// Centre offsets of the sub-squares along one axis of a node's square.
constexpr double kSubOffsets[CandidateGrid::kSubPerAxis] = {-0.375, -0.125, 0.125, 0.375};

}  // namespace

CandidateGrid::CandidateGrid(Area area)
    : area_(std::move(area)),
      nodes_(area_.FreeCells()),
      rows_(std::make_unique<std::atomic<const Rows*>[]>(static_cast<size_t>(area_.num_nodes()))) {
  for (int i = 0; i < area_.num_nodes(); ++i) rows_[i].store(nullptr);
}

namespace {

// The centre of sub-square c (< num_sub_squares()) of the free nodes `nodes`.
inline Point SubSquareCentre(const Cell* nodes, int c) {
  static_assert(CandidateGrid::kSubPerAxis == 4, "the shifts and the masks below");
  const Cell n = nodes[c >> 4];
  return {n.x + kSubOffsets[c & 3], n.y + kSubOffsets[(c >> 2) & 3]};
}

}  // namespace

Point CandidateGrid::candidate(int c) const {
  if (c >= num_sub_squares()) return CenterOf(nodes_[static_cast<size_t>(c - num_sub_squares())]);
  return SubSquareCentre(nodes_.data(), c);
}

float CandidateGrid::Row::operator[](int c) const {
  double gain = 0.0;
  Gather(&c, 1, &gain);
  return static_cast<float>(gain);
}

void CandidateGrid::Row::Gather(const int* index, int m, double* out) const {
  const int subs = grid_->num_sub_squares();
  const float* nodes = rows_->nodes.get();
  const std::uint16_t* seen = rows_->seen.get();
  const Cell* cells = grid_->nodes_.data();
  for (int i = 0; i < m; ++i) {
    const int c = index[i];
    if (c >= subs) {
      out[i] = nodes[c - subs];
    } else if (!((seen[c >> 4] >> (c & 15)) & 1u)) {
      out[i] = 0.0;
    } else {
      out[i] = static_cast<float>(UnblockedGain(detector_, SubSquareCentre(cells, c)));
    }
  }
}

CandidateGrid::Row CandidateGrid::KernelFrom(Cell detector) const {
  Row row;
  row.grid_ = this;
  row.rows_ = &RowsFrom(detector);
  row.detector_ = CenterOf(detector);
  return row;
}

const std::vector<int>& CandidateGrid::PartlyHiddenFrom(Cell detector) const {
  return RowsFrom(detector).partly_hidden;
}

std::int64_t CandidateGrid::RowBytes() const {
  return std::int64_t{size()} * static_cast<std::int64_t>(sizeof(float) + sizeof(std::uint16_t));
}

std::int64_t CandidateGrid::MemoryBytes() const { return row_count_.load() * RowBytes(); }

const CandidateGrid::Rows& CandidateGrid::RowsFrom(Cell detector) const {
  const size_t i = static_cast<size_t>(area_.Index(detector));
  if (const Rows* rows = rows_[i].load(std::memory_order_acquire)) return *rows;
  std::lock_guard<std::mutex> lock(mu_);
  if (rows_[i].load(std::memory_order_relaxed) == nullptr) {
    auto rows = std::make_unique<Rows>();
    rows->nodes = std::make_unique<float[]>(nodes_.size());
    rows->seen = std::make_unique<std::uint16_t[]>(nodes_.size());
    // The node averages from the gains in double precision (the rows keep floats).
    for (size_t k = 0; k < nodes_.size(); ++k) {
      double sum = 0.0;
      std::uint16_t seen = 0;
      for (int sub = 0; sub < kSubPerNode; ++sub) {
        const double g =
            InverseSquareGain(area_, detector, candidate(static_cast<int>(k) * kSubPerNode + sub));
        sum += g;
        if (g != 0.0) seen = static_cast<std::uint16_t>(seen | (1u << sub));
      }
      if (seen != 0 && seen != 0xFFFF) rows->partly_hidden.push_back(static_cast<int>(k));
      rows->nodes[k] = static_cast<float>(sum / kSubPerNode);
      rows->seen[k] = seen;
    }
    rows_[i].store(rows.get(), std::memory_order_release);
    storage_.push_back(std::move(rows));
    row_count_.fetch_add(1);
  }
  return *rows_[i].load(std::memory_order_relaxed);
}

namespace {

// Candidates fitted together: their kernel rows (in double) stay in the L2 cache through
// the Newton steps.
constexpr int kBlock = 256;

// The profile intensity mu and log-likelihood ll of the m candidates index[0..m), from
// the kernel rows of the visited nodes (rows[j] for nodes[j]); `warm` as for
// EstimateRunning (indexed by candidate, or null). `ll` is the log-likelihood plus
// b * sum_j T_j, the same for every candidate (the caller subtracts it once).
void FitBlock(const std::vector<NodeTotals>& nodes, const std::vector<CandidateGrid::Row>& rows,
              const int* index, int m, const RunningEstimatorOptions& options, float* warm,
              double* mu_out, double* ll_out) {
  using Eigen::ArrayXd;
  const double b = options.background_cps;
  const Eigen::Index v = static_cast<Eigen::Index>(nodes.size());
  thread_local Eigen::ArrayXXd kernel;  // Column j: k(v_j, c) for the block's candidates.
  kernel.resize(m, v);
  for (Eigen::Index j = 0; j < v; ++j) rows[j].Gather(index, m, &kernel(0, j));
  // The profile intensity of every candidate solves h(mu) = C with
  // h(mu) = sum_j M_j k_j / (b + mu k_j) (decreasing, convex) and C = sum_j T_j k_j. Newton
  // runs on 1 / h(mu) = 1 / C instead: 1 / h is increasing, concave and nearly linear in
  // mu (exactly linear with one visited node), so each step lands at or left of the root
  // and the next ones climb to it monotonically in a few steps. Candidates whose slope at 0
  // (h(0) - C) is not positive have mu = 0 (no source helps there).
  ArrayXd slope0 = ArrayXd::Zero(m);
  ArrayXd dwell_gain = ArrayXd::Zero(m);  // C
  for (Eigen::Index j = 0; j < v; ++j) {
    slope0 += kernel.col(j) * (nodes[j].counts / b - nodes[j].dwell);
    dwell_gain += nodes[j].dwell * kernel.col(j);
  }
  dwell_gain = dwell_gain.max(1e-300);
  // Start from the last answer or else from the moment estimate (M / T - b) / k of the
  // visited node with the largest kernel.
  const double lowest = std::max(1e-3, options.min_intensity_cps);
  ArrayXd mu = ArrayXd::Constant(m, std::max(1.0, options.min_intensity_cps));
  ArrayXd largest = ArrayXd::Zero(m);
  for (Eigen::Index j = 0; j < v; ++j) {
    const double excess = nodes[j].counts / nodes[j].dwell - b;
    const auto larger = kernel.col(j) > largest;
    mu = larger.select((excess / kernel.col(j)).max(lowest).min(options.max_intensity_cps), mu);
    largest = larger.select(kernel.col(j), largest);
  }
  if (warm != nullptr) {
    for (int k = 0; k < m; ++k) {
      if (warm[index[k]] > 0.0f) mu[k] = warm[index[k]];
    }
  }
  const ArrayXd active = (slope0 > 0.0).cast<double>();
  ArrayXd slope(m), curvature(m), ratio(m), step(m), next(m);  // Reused each step.
  for (int iter = 0; iter < 100; ++iter) {
    slope = -dwell_gain;
    curvature.setZero();
    for (Eigen::Index j = 0; j < v; ++j) {
      ratio = kernel.col(j) / (b + mu * kernel.col(j));
      slope += nodes[j].counts * ratio;
      curvature -= nodes[j].counts * ratio.square();
    }
    // slope = h - C and curvature = h'; the step on 1 / h is -h (h - C) / (C h').
    step = (curvature < 0.0).select(-(slope + dwell_gain) * slope / (dwell_gain * curvature), 0.0);
    // A step may at most divide mu by 4 (it overshot from the right of the root).
    // The log-likelihood is concave in mu: the best within the range is the root clamped to it.
    next = (mu + step).max(0.25 * mu).max(options.min_intensity_cps).min(options.max_intensity_cps);
    // Converged to 1e-5 relative, or to 1e-3 cps for intensities far below background.
    const double change = (active * (next - mu).abs() / mu.max(100.0)).maxCoeff();
    mu.swap(next);
    if (change <= 1e-5) break;
  }
  mu = (slope0 > 0.0).select(mu, options.min_intensity_cps);
  if (warm != nullptr) {
    for (int k = 0; k < m; ++k) warm[index[k]] = static_cast<float>(mu[k]);
  }
  // log L = sum_j M_j log(lambda_j) - T_j lambda_j, where sum_j T_j lambda_j = b T + mu C;
  // the b T is left to the caller.
  ArrayXd ll = -mu * dwell_gain;
  for (Eigen::Index j = 0; j < v; ++j) {
    if (nodes[j].counts > 0.0) ll += nodes[j].counts * (b + mu * kernel.col(j)).log();
  }
  Eigen::Map<ArrayXd>(mu_out, m) = mu;
  Eigen::Map<ArrayXd>(ll_out, m) = ll;
}

}  // namespace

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
  // The visited nodes' totals and kernel rows (row j holds k(v_j, c) for every candidate
  // c, so each pass is one vectorised sweep over the candidates).
  thread_local std::vector<NodeTotals> nodes;
  thread_local std::vector<CandidateGrid::Row> rows;
  nodes.clear();
  rows.clear();
  double background_ll = 0.0;
  double total_dwell = 0.0;
  for (int i = 0; i < area.num_nodes(); ++i) {
    const Cell c = area.CellAt(i);
    if (state.MeasurementCount(c) == 0) continue;
    nodes.push_back({c, state.SumCounts(c), state.SumDwell(c)});
    rows.push_back(grid.KernelFrom(c));
    background_ll += nodes.back().counts * std::log(b) - nodes.back().dwell * b;
    total_dwell += nodes.back().dwell;
  }
  auto fit = [&](const int* list, int m, double* mu_out, double* ll_out) {
    for (int first = 0; first < m; first += kBlock) {
      FitBlock(nodes, rows, list + first, std::min(kBlock, m - first), options, warm,
               mu_out + first, ll_out + first);
    }
  };
  // First every node whole; then sub-squares for the nodes
  // - where the source may be: a whole-node fit within kPlausible of the best one (only the
  //   kMostPlausible best while the source may still be almost anywhere, when no decision
  //   hangs on where in a node it is);
  // - next to the detector, where the stopping rule looks;
  // - within two nodes of a measurement with a clear signal (counts 3 sigma above the
  //   background), where a node's mean gain fits the counts badly;
  // - partly hidden by a wall from a measurement.
  constexpr double kPlausible = 15.0;  // Nats: a weight below 3e-7 of the best's.
  constexpr int kMostPlausible = 16;
  const int free_nodes = grid.size();
  thread_local std::vector<int> candidates;
  candidates.resize(static_cast<size_t>(free_nodes));
  for (int k = 0; k < free_nodes; ++k) candidates[k] = grid.num_sub_squares() + k;
  ArrayXd whole_mu(free_nodes), whole_ll(free_nodes);
  fit(candidates.data(), free_nodes, whole_mu.data(), whole_ll.data());
  thread_local std::vector<char> fine;
  fine.assign(static_cast<size_t>(area.num_nodes()), options.sub_squares_everywhere ? 1 : 0);
  auto mark = [&](Cell at, int radius) {
    for (int y = at.y - radius; y <= at.y + radius; ++y) {
      for (int x = at.x - radius; x <= at.x + radius; ++x) {
        if (area.InBounds({x, y})) fine[static_cast<size_t>(area.Index({x, y}))] = 1;
      }
    }
  };
  thread_local std::vector<int> plausible;
  plausible.clear();
  const double least = whole_ll.maxCoeff() - kPlausible;
  for (int k = 0; k < free_nodes; ++k) {
    if (whole_ll[k] >= least) plausible.push_back(k);
  }
  if (static_cast<int>(plausible.size()) > kMostPlausible) {
    std::nth_element(plausible.begin(), plausible.begin() + kMostPlausible, plausible.end(),
                     [&](int i, int j) { return whole_ll[i] > whole_ll[j]; });
    plausible.resize(kMostPlausible);
  }
  for (const int k : plausible) mark(grid.node(k), 0);
  mark(state.position(), 1);
  for (const NodeTotals& v : nodes) {
    if (v.counts - v.dwell * b > 3.0 * std::sqrt(v.dwell * b)) mark(v.node, 2);
    for (const int k : grid.PartlyHiddenFrom(v.node)) mark(grid.node(k), 0);
  }
  // The candidates: the sub-squares of the marked nodes, fitted now, then the other nodes
  // whole, as fitted above.
  candidates.clear();
  for (int k = 0; k < free_nodes; ++k) {
    if (!fine[static_cast<size_t>(area.Index(grid.node(k)))]) continue;
    for (int sub = 0; sub < CandidateGrid::kSubPerNode; ++sub) {
      candidates.push_back(k * CandidateGrid::kSubPerNode + sub);
    }
  }
  const int subs = static_cast<int>(candidates.size());
  for (int k = 0; k < free_nodes; ++k) {
    if (!fine[static_cast<size_t>(area.Index(grid.node(k)))]) {
      candidates.push_back(grid.num_sub_squares() + k);
    }
  }
  const int n = static_cast<int>(candidates.size());
  ArrayXd mu(n), ll(n);
  fit(candidates.data(), subs, mu.data(), ll.data());
  for (int i = subs; i < n; ++i) {
    const int k = candidates[i] - grid.num_sub_squares();
    mu[i] = whole_mu[k];
    ll[i] = whole_ll[k];
  }
  ll -= b * total_dwell;

  // Per sub-square: a whole-node candidate stands for all of its node's sub-squares.
  int best = 0;
  ll.maxCoeff(&best);
  const Point map = grid.candidate(candidates[best]);
  const Cell map_node = NearestNode(map);
  const Point detector = CenterOf(state.position());
  const double reach2 = options.reach_radius * options.reach_radius;
  double total = 0.0, near = 0.0, sxx = 0.0, syy = 0.0;
  double local = 0.0, lx = 0.0, ly = 0.0;
  const ArrayXd weight = (ll - ll[best]).max(-700.0).exp();
  for (int i = 0; i < n; ++i) {
    const double w = weight[i];
    if (w < 1e-26) continue;  // Nothing next to the best one's 1.
    const int c = candidates[i];
    const bool whole = c >= grid.num_sub_squares();
    const int first_sub = whole ? (c - grid.num_sub_squares()) * CandidateGrid::kSubPerNode : c;
    for (int sub = first_sub; sub < first_sub + (whole ? CandidateGrid::kSubPerNode : 1); ++sub) {
      const Point p = grid.candidate(sub);
      total += w;
      if (SquaredDistance(p, detector) <= reach2) near += w;
      sxx += w * (p.x - map.x) * (p.x - map.x);
      syy += w * (p.y - map.y) * (p.y - map.y);
      const Cell pn = NearestNode(p);
      if (std::abs(pn.x - map_node.x) <= 1 && std::abs(pn.y - map_node.y) <= 1) {
        local += w;
        lx += w * p.x;
        ly += w * p.y;
      }
    }
  }
  est.position = {lx / local, ly / local};
  est.intensity_cps = mu[best];
  est.log_likelihood_ratio = ll[best] - background_ll;
  est.has_signal = mu[best] > 0.0 && est.log_likelihood_ratio >= options.min_log_likelihood_ratio;
  // Near the source the posterior settles on one sub-square, often a neighbour of the
  // source's own (the 1 / d^2 of a sub-square centre cannot match the counts there, and the
  // intensity trades against the distance), so its own spread says too little: the floor
  // makes the errors at the planner's stops about one sigma (docs/services.md, the test).
  static constexpr double kMinSigma = 0.2;
  out.spread_x = std::sqrt(sxx / total);
  out.spread_y = std::sqrt(syy / total);
  est.sigma_x = std::max(out.spread_x, kMinSigma);
  est.sigma_y = std::max(out.spread_y, kMinSigma);
  thread_local std::vector<double> gains;
  gains.resize(nodes.size());
  for (size_t j = 0; j < nodes.size(); ++j) gains[j] = rows[j][candidates[best]];
  const double info = IntensityInformation(nodes, gains.data(), b, mu[best]);
  if (info > 0.0) est.sigma_intensity = 1.0 / std::sqrt(info);
  if (est.has_signal) out.probability_near_detector = near / total;
  return out;
}

MlEstimatorOptions MlOptionsOf(const RunningEstimatorOptions& options) {
  MlEstimatorOptions mo;
  mo.background_cps = options.background_cps;
  mo.min_intensity_cps = options.min_intensity_cps;
  mo.max_intensity_cps = options.max_intensity_cps;
  return mo;
}

absl::StatusOr<SourceEstimate> RefineEstimate(const Area& area,
                                              const std::vector<Measurement>& measurements,
                                              const RunningEstimatorOptions& options,
                                              const RunningEstimate* last) {
  absl::StatusOr<SourceEstimate> e = EstimateSource(area, measurements, MlOptionsOf(options));
  if (e.ok() && last != nullptr && last->estimate.has_signal && e->has_signal) {
    e->sigma_x = std::max(e->sigma_x, last->spread_x);
    e->sigma_y = std::max(e->sigma_y, last->spread_y);
  }
  return e;
}

}  // namespace radsearch
