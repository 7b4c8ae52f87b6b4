// Scenario generators: where searches happen. The training distribution of the authors'
// code, and the paper's test protocol on a given area.
#ifndef RADSEARCH_MODELS_SIM_SCENARIOS_H_
#define RADSEARCH_MODELS_SIM_SCENARIOS_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "models/sim/area.h"
#include "models/sim/search_env.h"

namespace radsearch {

struct Scenario {
  Area area;
  EpisodeSpec spec;
  // The scene's background rate b in cps, where it is its own (the evaluator's otherwise);
  // the search is told it.
  std::optional<double> background_cps;
};

// Draws scenarios. Generate(seed) is a pure function of the seed, so scenario i of a run
// can be recreated on any thread. Implementations are immutable and thread-safe.
class ScenarioGenerator {
 public:
  virtual ~ScenarioGenerator() = default;
  virtual Scenario Generate(std::uint64_t seed) const = 0;
};

// The training distribution (FACTS.md, from the authors' code): on a width x height area,
// one wall attached to one of the four borders (side uniform), 3..6 nodes from the
// perpendicular border, 4..8 nodes long; the detector starts on a uniform free node; the
// source sits uniformly inside a uniform free node's square (node + U(-0.5, 0.5) in each
// axis, so its nearest node is the drawn one; the authors' node + U(0, 1) would put some
// sources beyond the last row and column, where no node is within 0.5 m); a start on the
// source's node is redrawn (such an episode ends before its first move); I ~ U(3000, 7000).
struct TrainingScenarioOptions {
  int width = 10;  // Area size in nodes.
  int height = 10;
  double min_intensity_cps = 3000.0;
  double max_intensity_cps = 7000.0;
  // Draw I log-uniformly over [min, max] instead of uniformly (not the paper's recipe:
  // it spreads training over the weak sources that the tests also use).
  bool log_uniform_intensity = false;
  int min_wall_offset = 3;  // Wall position, nodes from the perpendicular border.
  int max_wall_offset = 6;
  int min_wall_length = 4;  // Wall length in nodes.
  int max_wall_length = 8;
  double wall_probability = 1.0;  // Share of episodes that have the wall.
};

class TrainingScenarios final : public ScenarioGenerator {
 public:
  explicit TrainingScenarios(TrainingScenarioOptions options = {}) : options_(options) {}
  Scenario Generate(std::uint64_t seed) const override;

 private:
  TrainingScenarioOptions options_;
};

// The paper's test protocol (section 2.3) on one area: a fixed start (the lower-left
// corner in the paper), a fixed intensity, and sources drawn uniformly over the free
// part of the area whose nearest node is not the start and can be reached from it.
class TestScenarios final : public ScenarioGenerator {
 public:
  TestScenarios(Area area, Cell start, double intensity_cps);
  // Every scenario has the source at `fixed_source` (only the noise differs): the
  // paper's estimation test repeats each of its nine positions.
  TestScenarios(Area area, Cell start, double intensity_cps, Point fixed_source);
  Scenario Generate(std::uint64_t seed) const override;

 private:
  Area area_;
  Cell start_;
  double intensity_cps_;
  std::vector<Cell> candidates_;  // Free, reachable nodes other than the start.
  std::optional<Point> fixed_source_;
};

// Training episodes on given layouts mixed into the training distribution (fine-tuning):
// with probability `layout_share` an episode uses one of `layouts` (uniformly), with a
// uniform free start, a source uniform over the free area whose node is not the start
// and can be reached from it, and the training intensity; otherwise a TrainingScenarios
// episode.
class MixedScenarios final : public ScenarioGenerator {
 public:
  MixedScenarios(TrainingScenarioOptions options, std::vector<Area> layouts, double layout_share);
  Scenario Generate(std::uint64_t seed) const override;

 private:
  TrainingScenarios base_;
  TrainingScenarioOptions options_;
  std::vector<Area> layouts_;
  double layout_share_;
};

// Scenes like those RAD-A2C (Proximal Policy Optimization for radiation source search,
// 2021) is tested on: a 20 x 20 area with 0-7 rectangular obstacles of 2-5 m (SiteFamily
// kObstacles, the count uniform), I log-uniform over 1e5-1e6 cps, b uniform over 10-51 cps,
// the source uniform over the free area and the start a uniform free node at least 10 m
// from it (both reachable from each other). The step limit (120 moves) is the caller's.
class RadA2cScenes final : public ScenarioGenerator {
 public:
  Scenario Generate(std::uint64_t seed) const override;
};

// The one-wall test area of the paper's Figure 4b as shipped in models/layouts/one-wall.txt:
// 10 x 10 with a wall at x = 5, y = 0..5.
Area OneWallArea();

// Draws an intensity from the training options (uniform or log-uniform).
double DrawIntensity(const TrainingScenarioOptions& options, Rng& rng);

// Draws a point uniformly inside the square of `node`.
Point UniformPointInNode(Cell node, Rng& rng);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_SCENARIOS_H_
