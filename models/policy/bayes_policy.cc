#include "models/policy/bayes_policy.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace radsearch {

namespace {

// The path length a node cut off from the detector counts with: far beyond any real one,
// so such a node (which cannot hold the source) never draws the detector.
constexpr double kCutOffDistance = 1000.0;
// Bytes each of the two caches (BFS distances, node gain rows) holds at most.
constexpr size_t kCacheBytes = size_t{2} << 20;

// E|a - a'| for two independent draws from the unnormalised weights f[0..n-1] with
// total z: 2 sum_k F(k) (1 - F(k)) with F the normalised cumulative sum.
double MeanAbsDifference(const double* f, int n, double z) {
  double cum = 0.0;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    cum += f[i];
    sum += cum * (z - cum);
  }
  return 2.0 * sum / (z * z);
}

}  // namespace

absl::Status BayesPolicy::Reset(const Area& area, const SearchSetup& setup) {
  if (absl::Status s = CheckBackground(setup, "bayes"); !s.ok()) return s;
  SourcePosteriorOptions posterior_options = options_.posterior;
  posterior_options.background_cps = setup.background_cps;
  posterior_options.background_uncertainty = setup.background_uncertainty;
  posterior_.emplace(area, posterior_options);
  observed_ = 0;
  // At most 2 MiB of BFS distances and 2 MiB of node gain rows (every node's up to 22 x 22).
  const size_t nodes = static_cast<size_t>(area.num_nodes());
  paths_.Reset(std::max<size_t>(16, kCacheBytes / (nodes * sizeof(int))));
  node_gains_.Reset(std::max<size_t>(16, kCacheBytes / (nodes * sizeof(double))));
  free_ = area.FreeCells();
  // A path visits each node at most once: lengths stay below the number of nodes.
  distance_pow_.resize(static_cast<size_t>(area.num_nodes()));
  for (size_t d = 0; d < distance_pow_.size(); ++d) {
    distance_pow_[d] = std::pow(static_cast<double>(d), options_.distance_power);
  }
  cut_off_pow_ = std::pow(kCutOffDistance, options_.distance_power);
  // Without walls nothing is hidden, and the tour never applies.
  visibility_ = options_.tour && area.num_walls() > 0 ? NodeVisibility::For(area) : nullptr;
  target_.reset();
  target_seen_ = 0.0;
  return absl::OkStatus();
}

void BayesPolicy::CatchUp(const SearchState& state) {
  const std::vector<Measurement>& h = state.history();
  for (; observed_ < h.size(); ++observed_) posterior_->Observe(h[observed_]);
  if (!h.empty()) next_dwell_ = h.back().dwell_seconds;
}

std::int64_t BayesPolicy::MemoryBytes() const {
  if (!posterior_) return 0;
  const std::int64_t nodes = posterior_->area().num_nodes();
  return posterior_->MemoryBytes() + static_cast<std::int64_t>(paths_.size()) * nodes * 4 +
         static_cast<std::int64_t>(node_gains_.size()) * nodes * 8 +
         static_cast<std::int64_t>(free_.capacity() * sizeof(Cell) +
                                   distance_pow_.capacity() * sizeof(double)) +
         (visibility_ ? visibility_->MemoryBytes() : 0);
}

std::int64_t BayesPolicy::MostMemoryBytes(int max_steps) const {
  if (!posterior_) return 0;
  const Area& area = posterior_->area();
  const std::int64_t nodes = area.num_nodes();
  // Rows a search may ask for: a few per move, and never more than the area's nodes.
  const std::int64_t lookups = std::min<std::int64_t>(16 * (std::int64_t{max_steps} + 1), nodes);
  return SourcePosterior::MostBytes(area, posterior_->options(), max_steps + 1) +
         std::min<std::int64_t>(static_cast<std::int64_t>(paths_.capacity()), lookups) * nodes * 4 +
         std::min<std::int64_t>(static_cast<std::int64_t>(node_gains_.capacity()), lookups) *
             nodes * 8 +
         nodes * static_cast<std::int64_t>(sizeof(Cell) + sizeof(double)) +
         (visibility_ ? visibility_->MemoryBytes() : 0);
}

const ShortestPaths& BayesPolicy::PathsFrom(Cell node) {
  return paths_.Get(posterior_->area().Index(node),
                    [&] { return ShortestPaths(posterior_->area(), node); });
}

const std::vector<double>& BayesPolicy::NodeGainsFrom(Cell detector) {
  return node_gains_.Get(posterior_->area().Index(detector), [&] {
    std::vector<double> row;
    posterior_->NodeMeanGains(detector, &row);
    return row;
  });
}

std::optional<double> BayesPolicy::LearnedBackground(const SearchState& state) {
  if (!(posterior_->options().background_uncertainty > 0.0)) return std::nullopt;
  CatchUp(state);
  return posterior_->BackgroundMean();
}

bool BayesPolicy::SourceReached(const SearchState& state) {
  CatchUp(state);
  return posterior_->MassWithin(CenterOf(state.position()), options_.reach_radius) >=
         options_.stop_probability;
}

double BayesPolicy::NodeSpread(const std::vector<double>& mass) {
  const Area& area = posterior_->area();
  thread_local std::vector<double> marginal_x, marginal_y;
  marginal_x.assign(static_cast<size_t>(area.width()), 0.0);
  marginal_y.assign(static_cast<size_t>(area.height()), 0.0);
  double total = 0.0;
  for (int i = 0; i < area.num_nodes(); ++i) {
    const Cell c = area.CellAt(i);
    marginal_x[static_cast<size_t>(c.x)] += mass[i];
    marginal_y[static_cast<size_t>(c.y)] += mass[i];
    total += mass[i];
  }
  return MeanAbsDifference(marginal_x.data(), area.width(), total) +
         MeanAbsDifference(marginal_y.data(), area.height(), total);
}

double BayesPolicy::NetSignal(Cell here, const std::vector<double>& mass) {
  const std::vector<double>& intensity = posterior_->NodeIntensityMean();
  const std::vector<double>& g = NodeGainsFrom(here);
  double net = 0.0;
  for (const Cell c : free_) {
    const size_t j = static_cast<size_t>(posterior_->area().Index(c));
    net += mass[j] * g[j] * intensity[j];
  }
  return net;
}

double BayesPolicy::WeightFor(double net, const std::vector<double>& mass) {
  if (options_.spread_weight <= 0.0) return 0.0;
  if (net <= options_.spread_signal_ratio * posterior_->BackgroundMean()) {
    return options_.spread_weight;
  }
  return options_.strong_spread_weight > 0.0 && NodeSpread(mass) > options_.strong_spread_min
             ? options_.strong_spread_weight
             : 0.0;
}

bool BayesPolicy::PowerFor(double net) const {
  return options_.distance_power != 1.0 &&
         net > options_.power_signal_ratio * posterior_->BackgroundMean();
}

double BayesPolicy::SpreadWeight(const SearchState& state) {
  if (options_.spread_weight <= 0.0) return 0.0;
  CatchUp(state);
  const std::vector<double>& mass = posterior_->NodeMass();
  return WeightFor(NetSignal(state.position(), mass), mass);
}

BayesPolicy::Preview BayesPolicy::PreviewAt(Cell node, const std::vector<double>& mass,
                                            bool lookahead, bool spread) {
  constexpr double kMinMass = 1e-6;  // Nodes below it are left out.
  constexpr double kStep = 1.0;      // u grid step: about one standard deviation.
  constexpr double kWindow = 5.0;    // Standard deviations a node's likelihood reaches.
  const Area& area = posterior_->area();
  const int here = area.Index(node);
  const std::vector<double>& intensity = posterior_->NodeIntensityMean();
  const std::vector<double>& intensity_var = posterior_->NodeIntensityVariance();
  const std::vector<double>& g = NodeGainsFrom(node);
  // Per-thread scratch (a planner holds many policies).
  thread_local std::vector<int> active;
  thread_local Eigen::ArrayXd u_mean, u_sd, weight;
  thread_local std::vector<Cell> next;             // The free neighbours m.
  thread_local std::vector<double> next_distance;  // D(m, candidate), candidate-major.
  thread_local std::vector<double> likelihood, marginal_x, marginal_y, expected_next;  // Per u.
  active.clear();  // Indices into free_.
  for (int k = 0; k < static_cast<int>(free_.size()); ++k) {
    const int j = area.Index(free_[k]);
    if (j != here && mass[j] > kMinMass) active.push_back(k);
  }
  Preview out;
  if (active.empty()) return out;
  const int n = static_cast<int>(active.size());
  u_mean.resize(n);
  u_sd.resize(n);
  weight.resize(n);
  const double t = next_dwell_;
  const std::vector<double>& background = posterior_->NodeBackgroundMean();
  for (int k = 0; k < n; ++k) {
    const size_t j = static_cast<size_t>(area.Index(free_[active[k]]));
    const double b = background[j];
    // Counts given the source's node j (the gain averaged over the node's square).
    const double mean = t * (b + g[j] * intensity[j]);
    const double var = t * t * g[j] * g[j] * intensity_var[j];
    u_mean[k] = 2.0 * std::sqrt(mean);
    u_sd[k] = std::sqrt((mean + var) / mean);
    weight[k] = mass[j] / u_sd[k];
  }
  // The path lengths from the free neighbours of `node` to each candidate.
  next.clear();
  if (lookahead) {
    for (Move m : kAllMoves) {
      const Cell c = Neighbor(node, m);
      if (area.IsFree(c)) next.push_back(c);
    }
  }
  const int moves = static_cast<int>(next.size());
  next_distance.resize(static_cast<size_t>(moves) * n);
  for (int q = 0; q < moves; ++q) {
    const ShortestPaths& d = PathsFrom(next[q]);
    for (int k = 0; k < n; ++k) {
      const int dist = d.Distance(free_[active[k]]);
      next_distance[static_cast<size_t>(k) * moves + q] = dist < 0 ? kCutOffDistance : dist;
    }
  }
  // Each node adds to the u grid points within kWindow of its standard deviations: per
  // point the total likelihood z, the two marginals of the posterior given u and the
  // path length expected from each next node (unnormalised, times z).
  const double lo = (u_mean - kWindow * u_sd).minCoeff();
  const double hi = (u_mean + kWindow * u_sd).maxCoeff();
  const int points = static_cast<int>((hi - lo) / kStep) + 1;
  const int width = spread ? area.width() : 0;
  const int height = spread ? area.height() : 0;
  likelihood.assign(static_cast<size_t>(points), 0.0);
  marginal_x.assign(static_cast<size_t>(points) * width, 0.0);
  marginal_y.assign(static_cast<size_t>(points) * height, 0.0);
  expected_next.assign(static_cast<size_t>(points) * moves, 0.0);
  for (int k = 0; k < n; ++k) {
    const Cell c = free_[active[k]];
    const double* dist = next_distance.data() + static_cast<size_t>(k) * moves;
    const int first =
        std::max(0, static_cast<int>(std::ceil((u_mean[k] - kWindow * u_sd[k] - lo) / kStep)));
    const int last =
        std::min(points - 1, static_cast<int>((u_mean[k] + kWindow * u_sd[k] - lo) / kStep));
    for (int i = first; i <= last; ++i) {
      const double r = (lo + i * kStep - u_mean[k]) / u_sd[k];
      const double v = weight[k] * std::exp(-0.5 * r * r);
      const size_t at = static_cast<size_t>(i);
      likelihood[at] += v;
      if (spread) {
        marginal_x[at * width + c.x] += v;
        marginal_y[at * height + c.y] += v;
      }
      for (int q = 0; q < moves; ++q) expected_next[at * moves + q] += v * dist[q];
    }
  }
  double total = 0.0;
  for (int i = 0; i < points; ++i) {
    const size_t at = static_cast<size_t>(i);
    const double z = likelihood[at];
    if (!(z > 1e-300)) continue;
    total += z;
    if (spread) {
      out.spread += z * (MeanAbsDifference(&marginal_x[at * width], width, z) +
                         MeanAbsDifference(&marginal_y[at * height], height, z));
    }
    if (moves > 0) {
      const double* e = &expected_next[at * moves];
      out.distance += z + *std::min_element(e, e + moves);  // One move, then the best next.
    }
  }
  if (total > 0.0) {
    // No spread and no path left if the source is at `node`.
    out.spread *= (1.0 - mass[here]) / total;
    out.distance *= (1.0 - mass[here]) / total;
  }
  // A node shut in by walls has no move after it: its path is the plain expected one.
  if (lookahead && moves == 0) out.distance = PowerMeanDistance(node, mass, false);
  return out;
}

double BayesPolicy::PowerMeanDistance(Cell node, const std::vector<double>& mass, bool power) {
  const ShortestPaths& d = PathsFrom(node);
  const Area& area = posterior_->area();
  double sum = 0.0;  // E[D^p] (E[D] without the power); the masses sum to 1.
  for (int i = 0; i < area.num_nodes(); ++i) {
    if (mass[i] == 0.0) continue;
    const int dist = d.Distance(area.CellAt(i));
    if (power) {
      sum += mass[i] * (dist < 0 ? cut_off_pow_ : distance_pow_[static_cast<size_t>(dist)]);
    } else {
      sum += mass[i] * (dist < 0 ? kCutOffDistance : dist);
    }
  }
  return power ? std::pow(sum, 1.0 / options_.distance_power) : sum;
}

double BayesPolicy::DistanceScore(const SearchState& state, Cell node) {
  CatchUp(state);
  const std::vector<double>& mass = posterior_->NodeMass();
  const bool power = PowerFor(NetSignal(state.position(), mass));
  return options_.lookahead && !power ? PreviewAt(node, mass, true, false).distance
                                      : PowerMeanDistance(node, mass, power);
}

double BayesPolicy::ExpectedSpread(const SearchState& state, Cell node) {
  CatchUp(state);
  return PreviewAt(node, posterior_->NodeMass(), false, true).spread;
}

bool BayesPolicy::Gathered(const std::vector<double>& mass) {
  const Area& area = posterior_->area();
  const int top = static_cast<int>(std::max_element(mass.begin(), mass.end()) - mass.begin());
  const ShortestPaths& d = PathsFrom(area.CellAt(top));
  double near = 0.0;
  for (const Cell c : free_) {
    const int dist = d.Distance(c);
    if (dist >= 0 && dist <= options_.local_moves) near += mass[static_cast<size_t>(area.Index(c))];
  }
  return near >= options_.local_mass;
}

const std::vector<BayesPolicy::Candidate>& BayesPolicy::Candidates(
    const std::vector<double>& mass) {
  constexpr double kMinMass = 1e-6;  // Nodes below it are left out.
  thread_local std::vector<Candidate> out;
  out.clear();
  const Area& area = posterior_->area();
  const std::vector<double>& intensity = posterior_->NodeIntensityMean();
  const double rate = options_.see_ratio * posterior_->BackgroundMean();
  for (const Cell c : free_) {
    const int j = area.Index(c);
    if (mass[j] > kMinMass) out.push_back({j, c, mass[j], intensity[j] / rate});
  }
  return out;
}

bool BayesPolicy::SeenBy(int node, const Candidate& c) const {
  const Cell n = posterior_->area().CellAt(node);
  const double dx = c.cell.x - n.x;
  const double dy = c.cell.y - n.y;
  return dx * dx + dy * dy <= c.reach2 && visibility_->Sees(node, c.index);
}

double BayesPolicy::Seen(int node, const std::vector<Candidate>& candidates) const {
  double seen = 0.0;
  for (const Candidate& c : candidates) {
    if (SeenBy(node, c)) seen += c.mass;
  }
  return seen;
}

std::optional<Move> BayesPolicy::TourMove(Cell here, const std::vector<double>& mass) {
  const Area& area = posterior_->area();
  if (target_ == here) target_.reset();
  // What the detector sees from here is the rule's to weigh; a target is worth only what
  // it would show beyond that.
  const std::vector<Candidate>& all = Candidates(mass);
  thread_local std::vector<Candidate> unseen;
  unseen.clear();
  const int at = area.Index(here);
  double seen_here = 0.0;
  double hidden = 0.0;  // Behind walls from here.
  for (const Candidate& c : all) {
    if (SeenBy(at, c)) {
      seen_here += c.mass;
    } else {
      unseen.push_back(c);
      if (!visibility_->Sees(at, c.index)) hidden += c.mass;
    }
  }
  if (seen_here >= options_.local_mass) return std::nullopt;
  if (target_ && Seen(area.Index(*target_), unseen) < 0.5 * target_seen_) target_.reset();
  if (!target_) {
    if (hidden < options_.hidden_mass) return std::nullopt;
    const ShortestPaths& from_here = PathsFrom(here);
    double best = 0.0;
    for (const Cell c : free_) {
      const int dist = from_here.Distance(c);
      if (dist <= 0) continue;
      const double seen = Seen(area.Index(c), unseen);
      if (seen > best * dist) {
        best = seen / dist;
        target_ = c;
        target_seen_ = seen;
      }
    }
    if (!target_) return std::nullopt;
  }
  return PathsFrom(*target_).StepToward(here);
}

void BayesPolicy::Replay(const SearchState& state) {
  // NextMove's state changes: the posterior, and the tour target; scoring the moves changes
  // nothing.
  CatchUp(state);
  if (visibility_) {
    const std::vector<double>& mass = posterior_->NodeMass();
    if (!Gathered(mass) && TourMove(state.position(), mass)) return;
  }
  target_.reset();
}

std::optional<Move> BayesPolicy::NextMove(const SearchState& state) {
  CatchUp(state);
  const std::vector<double>& mass = posterior_->NodeMass();
  const Cell here = state.position();
  if (visibility_ && !Gathered(mass)) {
    if (std::optional<Move> m = TourMove(here, mass)) return m;
  }
  target_.reset();
  // The net signal sets the weight w and whether the power mean applies (the plain rule
  // needs neither).
  const bool plain = options_.spread_weight <= 0.0 && options_.distance_power == 1.0;
  const double net = plain ? 0.0 : NetSignal(here, mass);
  const double w = WeightFor(net, mass);
  const bool power = PowerFor(net);
  const bool lookahead = options_.lookahead && !power;
  std::optional<Move> best;
  double best_score = std::numeric_limits<double>::infinity();
  for (Move m : kAllMoves) {
    const Cell n = Neighbor(here, m);
    if (!posterior_->area().IsFree(n)) continue;
    Preview preview;
    if (lookahead || w > 0.0) preview = PreviewAt(n, mass, lookahead, w > 0.0);
    const double distance = lookahead ? preview.distance : PowerMeanDistance(n, mass, power);
    const double score =
        distance + w * preview.spread + options_.revisit_penalty * state.MeasurementCount(n);
    if (score < best_score) {
      best_score = score;
      best = m;
    }
  }
  return best;
}

}  // namespace radsearch
