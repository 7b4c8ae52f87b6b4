// A Bayesian navigator that needs no training: policy `bayes`.
#ifndef RADSEARCH_MODELS_POLICY_BAYES_POLICY_H_
#define RADSEARCH_MODELS_POLICY_BAYES_POLICY_H_

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "common/lru_cache.h"
#include "models/estimate/running_estimator.h"
#include "models/estimate/source_posterior.h"
#include "models/policy/policy.h"
#include "models/sim/node_visibility.h"
#include "models/sim/shortest_paths.h"

namespace radsearch {

// Keeps a SourcePosterior over (position, intensity) and moves to the free neighbour n
// with the lowest
//   score(n) = L(n) + w * E_z[ S(post | z measured at n) ]
//              + revisit_penalty * (measurements already taken at n)
//
// D is the shortest-path distance around walls to the source's node s, so no layout can
// trap it: every move shortens the path still expected or buys information. The distance
// term L looks one measurement ahead (lookahead, the default):
//   L(n) = P(s != n) * E_z[ 1 + min_m E[ D(m, s) | z measured at n, s != n ] ],
// m over the free neighbours of n: the path still expected after the move to n if the move
// after it is chosen knowing the counts z taken at n. It is E[D(n, s)] plus the moves the
// next choice is expected to lose, so it prefers a node whose measurement will tell which
// way to go on. Without lookahead, or where the power mean applies (below), L(n) is
// M_p[D(n, s)]: the power mean over the posterior, (E_post[ D^p ])^(1/p), p =
// distance_power; p = 1 is the posterior-expected path length. Above 1 it weighs the far
// candidates more than their mass alone, so the detector keeps nearer to candidates far
// apart instead of walking toward the bulk of the mass. That can pay only while the
// measurements on the way will tell the candidates apart, so the power mean applies where
// the posterior-expected net signal at the detector (counts per second above the
// background) exceeds power_signal_ratio times the background. The default is p = 1.
//
// S is the spread of the source's node, E|x - x'| + |y - y'| over two independent draws
// from the posterior (grid steps, walls ignored: a measure of what is still unknown about
// where to walk, computed from the two marginals in O(nodes)). E_z averages it over the
// counts z the next measurement at n may give (no spread if the source is at n), so the
// term prefers moves whose measurement tells the candidate sources apart, also where that
// does not change the next move (what the look-ahead counts). The measurement model of E_z
// (both terms): given the
// source's node j (intensity mean I_j and variance V_j from the posterior), u = 2 sqrt(z)
// is normal with mean 2 sqrt(mu_j) and variance (mu_j + var_j) / mu_j, mu_j = t (b + g I_j),
// var_j = t^2 g^2 V_j, g = 1 / d^2 averaged over the posterior's positions in j's square
// (0 behind a wall), b the search's background and t the last measurement's dwell; E_z is a
// sum over a grid of u with step 1, one pass for both terms. Cost per move: O(nodes x u
// points x 4) per neighbour plus one pass over the hypotheses. Memory is bounded at any area
// size: the posterior's (SourcePosteriorOptions::max_positions) and three LRU caches.
//
// The weight w is spread_weight while the posterior-expected net signal at the detector
// (counts per second above the background) is at most
// spread_signal_ratio * background. Above it w is strong_spread_weight while the
// posterior's S now exceeds strong_spread_min moves, and 0 once it does not: with a
// strong signal the measurements on the shortest way in tell the candidates apart anyway,
// a detour for information only costs moves, and the fixed tie order (which walks
// straight lines, not staircases) breaks mirror images better. Early on, though, a few
// strong measurements still leave the source on a curve that trades its distance against
// its unknown intensity, and the plain distance rule walks off along it.
//
// The revisit term breaks the one loop the greedy rule has: where walls hide the source,
// measurements stop changing the posterior, and two neighbours can keep pointing at
// each other. Ties go to the first of up, down, left, right.
//
// The tour (options.tour). Where the posterior's mass is spread over places the detector
// cannot see from where it stands (rooms off a corridor, the far side of a large area), the
// rule above waits between them: its expected path is shortest in the middle. So while
// walls hide at least hidden_mass of the mass from the detector, it walks the shortest path
// to a target node instead, unless the mass has gathered (at least local_mass of it within
// local_moves moves of the most likely node) or the detector sees at least local_mass from
// where it stands (a signal the rule should follow). On open ground the rule alone searches
// better, and a target already chosen is kept while the hidden share falls.
// A node n sees the mass at node j when no wall blocks the line from n to any part of j's
// square (NodeVisibility) and E[I | j] / |n - j|^2 >= see_ratio * b: a measurement at n
// would show the source at least see_ratio times the background above it. The target is
// the node maximising
//   seen(n) / D(detector, n),  seen(n) = the mass n sees that the detector does not,
// the mass newly shown per move of the way. The detector keeps the target until it stands
// on it, or until seen(target) has fallen below half its value when chosen (the
// measurements on the way ruled that mass out); then it picks the next. Cost: a pass over
// free nodes x nodes holding mass per target chosen, O(nodes holding mass) per other move,
// and the area's visibility matrix (shared by the searches on one layout; none on an area
// without walls, where nothing is hidden and the tour never applies).
//
// How each default was chosen, with its figures: docs/bayes-tuning.md.
class BayesPolicy final : public Policy {
 public:
  // SourcePosteriorOptions' defaults but for the intensity range and prior. The range,
  // kMaxIntensityCps over kIntensityLevels log-spaced levels (a step of x 1.68), reaches past
  // the strongest source a search accepts (kMaxSourceIntensityCps, 1e7 cps), so that no
  // source is stronger than every hypothesis. The prior is proportional to
  // I^kIntensityPriorPower over the levels (density I^-1/2 in I) up to
  // kIntensityPriorKneeCps, and to I^-2 above (a quarter of its mass): it favours strong
  // sources, so that the measurements that see no source rule out the ground they cover more
  // sharply, but not the far stronger ones that only the counts can tell of.
  static constexpr double kMaxIntensityCps = 1e8;
  static constexpr int kIntensityLevels = 32;
  static constexpr double kIntensityPriorPower = 0.5;
  static constexpr double kIntensityPriorKneeCps = 1e5;
  static SourcePosteriorOptions DefaultPosterior() {
    SourcePosteriorOptions o;
    o.max_intensity_cps = kMaxIntensityCps;
    o.intensity_prior_knee_cps = kIntensityPriorKneeCps;
    o.intensity_levels = kIntensityLevels;
    o.intensity_prior_power = kIntensityPriorPower;
    return o;
  }

  struct Options {
    // The posterior's grids and intensity prior; its background_cps and
    // background_uncertainty are replaced by the search's (SearchSetup) at every Reset.
    SourcePosteriorOptions posterior = DefaultPosterior();
    double distance_power = 1.0;       // p above; 1 = the posterior-expected path length.
    double power_signal_ratio = 0.3;   // Net signal / background above which p applies.
    bool lookahead = true;             // L above looks one measurement ahead.
    double spread_weight = 0.3;        // w above; 0 = no spread term.
    double spread_signal_ratio = 1.0;  // Net signal / background up to which w applies.
    // w above that signal while the source's node is still spread by more than
    // strong_spread_min moves (0 = the plain rule there).
    double strong_spread_weight = 0.15;
    double strong_spread_min = 1.0;

    double revisit_penalty = 0.15;

    // The tour above; false = the rule above everywhere.
    bool tour = true;
    double see_ratio = 1.0;   // Net rate a target must show, times the background.
    double local_mass = 0.3;  // The rule above applies once this much mass lies ...
    int local_moves = 3;      // ... within this many moves of the most likely node.
    // The tour applies only while walls hide at least this much of the mass from the
    // detector (on an open area the rule alone searches better).
    double hidden_mass = 0.5;
    // SourceReached() when the posterior puts at least this probability on the source
    // lying within reach_radius of the detector's node (as the planner's rule,
    // RunningEstimatorOptions::reach_radius).
    double stop_probability = 0.95;
    double reach_radius = RunningEstimatorOptions{}.reach_radius;
  };

  explicit BayesPolicy(Options options) : options_(options) {}

  std::string name() const override { return "bayes"; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override;
  std::optional<Move> NextMove(const SearchState& state) override;
  // The posterior and the tour, without scoring the moves.
  void Replay(const SearchState& state) override;
  bool KeepsPosterior() const override { return true; }
  // The posterior, its cached gain rows (2 MiB at most), and at most 2 MiB each of BFS
  // distances and node gain rows; the scratch of a decision is per thread.
  std::int64_t MemoryBytes() const override;
  std::int64_t MostMemoryBytes(int max_steps) const override;
  // The posterior mean of the background, where it is uncertain (after taking in `state`).
  std::optional<double> LearnedBackground(const SearchState& state) override;

  const Options& options() const { return options_; }

  // The posterior after the measurements seen so far (requires Reset).
  const SourcePosterior& posterior() const { return *posterior_; }

  // E_z[S] of the rule above: the expected spread, in moves, of the source's node after a
  // measurement at `node` (requires Reset; takes in `state` first).
  double ExpectedSpread(const SearchState& state, Cell node);

  // The distance term L of the rule above for the next move from the detector's node, in
  // moves: the look-ahead, or M_p[D(node, s)] (E[D(node, s)] where the signal is too weak
  // for the power) (after taking in `state`).
  double DistanceScore(const SearchState& state, Cell node);

  // The weight w of the rule above for the next move from the detector's node (after taking
  // in `state`).
  double SpreadWeight(const SearchState& state);

  // The node the tour walks to, where it does (after the latest NextMove).
  std::optional<Cell> tour_target() const { return target_; }

  // The stopping rule: the posterior probability that the source lies within
  // options.reach_radius of the detector's node is at least options.stop_probability
  // (after taking in `state`).
  bool SourceReached(const SearchState& state);

 private:
  void CatchUp(const SearchState& state);
  const ShortestPaths& PathsFrom(Cell node);
  // M_p[D(node, s)] with `power`, else E[D(node, s)]; `mass` is NodeMass().
  double PowerMeanDistance(Cell node, const std::vector<double>& mass, bool power);
  // The posterior-expected net signal at `here`, counts per second above the background.
  double NetSignal(Cell here, const std::vector<double>& mass);
  // w of the rule above, and whether it takes the power mean, given NetSignal.
  double WeightFor(double net, const std::vector<double>& mass);
  bool PowerFor(double net) const;
  // S of the posterior now: E|x - x'| + |y - y'| of the source's node; `mass` is NodeMass().
  double NodeSpread(const std::vector<double>& mass);
  // What a measurement at `node` is expected to leave: the look-ahead L(node) (when
  // `lookahead`) and E_z[S] (when `spread`), 0 where not asked for; `mass` is the
  // posterior's NodeMass().
  struct Preview {
    double distance = 0.0;
    double spread = 0.0;
  };
  Preview PreviewAt(Cell node, const std::vector<double>& mass, bool lookahead, bool spread);

  // Whether local_mass of the mass lies within local_moves of the most likely node.
  bool Gathered(const std::vector<double>& mass);
  // The nodes holding mass, with what seen() needs of them.
  struct Candidate {
    int index;
    Cell cell;
    double mass;
    double reach2;  // The squared distance within which a node sees it, m^2.
  };
  const std::vector<Candidate>& Candidates(const std::vector<double>& mass);
  bool SeenBy(int node, const Candidate& c) const;
  double Seen(int node, const std::vector<Candidate>& candidates) const;
  // The tour's next move, or nullopt where it has no target worth walking to.
  std::optional<Move> TourMove(Cell here, const std::vector<double>& mass);

  Options options_;
  std::optional<SourcePosterior> posterior_;
  std::shared_ptr<const NodeVisibility> visibility_;  // With options.tour and walls.
  std::optional<Cell> target_;
  double target_seen_ = 0.0;  // seen(target) when it was chosen.
  size_t observed_ = 0;
  LruCache<ShortestPaths> paths_;     // BFS from nodes, on demand (the latest used).
  std::vector<double> distance_pow_;  // d^p for every path length d on the area.
  double cut_off_pow_ = 0.0;          // The p-th power of the length given a cut-off node.
  // Gains from a detector node to each node's square, the posterior's averaged per node
  // (the latest used), and the free nodes.
  const std::vector<double>& NodeGainsFrom(Cell detector);
  LruCache<std::vector<double>> node_gains_;
  std::vector<Cell> free_;
  double next_dwell_ = 1.0;  // Assumed dwell of the next measurement: the last one's.
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_BAYES_POLICY_H_
