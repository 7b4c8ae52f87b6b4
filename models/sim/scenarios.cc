#include "models/sim/scenarios.h"

#include <cmath>

#include "models/sim/shortest_paths.h"
#include "models/sim/site_layouts.h"

namespace radsearch {

Point UniformPointInNode(Cell node, Rng& rng) {
  // Half-open [-0.5, 0.5) keeps NearestNode of the point equal to `node`.
  return {node.x + UniformReal(rng, -0.5, 0.5), node.y + UniformReal(rng, -0.5, 0.5)};
}

double DrawIntensity(const TrainingScenarioOptions& options, Rng& rng) {
  if (options.log_uniform_intensity) {
    return std::exp(
        UniformReal(rng, std::log(options.min_intensity_cps), std::log(options.max_intensity_cps)));
  }
  return UniformReal(rng, options.min_intensity_cps, options.max_intensity_cps);
}

Area OneWallArea() {
  std::vector<Cell> walls;
  walls.reserve(6);
  for (int y = 0; y < 6; ++y) walls.push_back({5, y});
  return *Area::FromWalls(10, 10, walls);
}

MixedScenarios::MixedScenarios(TrainingScenarioOptions options, std::vector<Area> layouts,
                               double layout_share)
    : base_(options),
      options_(options),
      layouts_(std::move(layouts)),
      layout_share_(layout_share) {}

Scenario RadA2cScenes::Generate(std::uint64_t seed) const {
  Rng rng = MakeRng(seed, 0x7ada2c);
  SiteOptions site{SiteFamily::kObstacles, 20, 20, DeriveSeed(seed, 0x51)};
  site.obstacles = UniformInt(rng, 0, 7);
  Area area = *GenerateSite(site);  // A valid size: never an error.
  const std::vector<Cell> free = area.FreeCells();
  const double intensity = std::exp(UniformReal(rng, std::log(1e5), std::log(1e6)));
  const double background = UniformReal(rng, 10.0, 51.0);
  for (;;) {
    const Cell node = free[UniformInt(rng, 0, static_cast<int>(free.size()) - 1)];
    const Point source = UniformPointInNode(node, rng);
    std::vector<Cell> starts;
    for (const Cell c : free) {  // Every free node reaches every other (GenerateSite).
      if (SquaredDistance(CenterOf(c), source) >= 100.0) starts.push_back(c);
    }
    if (starts.empty()) continue;
    const Cell start = starts[UniformInt(rng, 0, static_cast<int>(starts.size()) - 1)];
    return {std::move(area), {start, source, intensity, DeriveSeed(seed, 0x90)}, background};
  }
}

Scenario MixedScenarios::Generate(std::uint64_t seed) const {
  Rng rng = MakeRng(seed, 0x313);
  if (layouts_.empty() || !(UniformReal(rng, 0.0, 1.0) < layout_share_))
    return base_.Generate(seed);
  const Area& area = layouts_[UniformInt(rng, 0, static_cast<int>(layouts_.size()) - 1)];
  const std::vector<Cell> free = area.FreeCells();
  const Cell start = free[UniformInt(rng, 0, static_cast<int>(free.size()) - 1)];
  TestScenarios test(area, start, DrawIntensity(options_, rng));
  Scenario s = test.Generate(DeriveSeed(seed, 0x1a));
  if (s.spec.source.x == start.x && s.spec.source.y == start.y) return base_.Generate(seed);
  return s;
}

Scenario TrainingScenarios::Generate(std::uint64_t seed) const {
  Rng rng = MakeRng(seed, 0x7a11);
  const int w = options_.width;
  const int h = options_.height;
  std::vector<Cell> walls;
  if (UniformReal(rng, 0.0, 1.0) < options_.wall_probability) {
    const int side = UniformInt(rng, 0, 3);  // 0 bottom, 1 top, 2 left, 3 right.
    const int offset = UniformInt(rng, options_.min_wall_offset, options_.max_wall_offset);
    const int length = UniformInt(rng, options_.min_wall_length, options_.max_wall_length);
    for (int k = 0; k < length; ++k) {
      switch (side) {
        case 0:
          walls.push_back({offset, k});
          break;
        case 1:
          walls.push_back({offset, h - 1 - k});
          break;
        case 2:
          walls.push_back({k, offset});
          break;
        default:
          walls.push_back({w - 1 - k, offset});
          break;
      }
    }
  }
  // Offsets and lengths within the defaults always fit a 10 x 10 area; clip otherwise.
  std::vector<Cell> on_area;
  for (Cell c : walls) {
    if (c.x >= 0 && c.y >= 0 && c.x < w && c.y < h) on_area.push_back(c);
  }
  absl::StatusOr<Area> area = Area::FromWalls(w, h, on_area);
  Area a = area.ok() ? *std::move(area) : Area::Empty(w, h);

  const std::vector<Cell> free = a.FreeCells();
  auto pick = [&]() { return free[UniformInt(rng, 0, static_cast<int>(free.size()) - 1)]; };
  const Cell source_node = pick();
  const ShortestPaths paths(a, source_node);
  Cell start = pick();
  while (start == source_node || paths.Distance(start) == ShortestPaths::kUnreachable) {
    start = pick();
  }
  Scenario s{std::move(a), {}, std::nullopt};
  s.spec.start = start;
  s.spec.source = UniformPointInNode(source_node, rng);
  s.spec.intensity_cps = UniformReal(rng, options_.min_intensity_cps, options_.max_intensity_cps);
  s.spec.seed = DeriveSeed(seed, 0xe1);
  return s;
}

TestScenarios::TestScenarios(Area area, Cell start, double intensity_cps)
    : area_(std::move(area)), start_(start), intensity_cps_(intensity_cps) {
  const ShortestPaths paths(area_, start_);
  for (Cell c : area_.FreeCells()) {
    if (c != start_ && paths.Distance(c) != ShortestPaths::kUnreachable) {
      candidates_.push_back(c);
    }
  }
}

TestScenarios::TestScenarios(Area area, Cell start, double intensity_cps, Point fixed_source)
    : TestScenarios(std::move(area), start, intensity_cps) {
  fixed_source_ = fixed_source;
}

Scenario TestScenarios::Generate(std::uint64_t seed) const {
  Rng rng = MakeRng(seed, 0x7e57);
  Scenario s{area_, {}, std::nullopt};
  s.spec.start = start_;
  s.spec.intensity_cps = intensity_cps_;
  s.spec.seed = DeriveSeed(seed, 0xe1);
  if (fixed_source_) {
    s.spec.source = *fixed_source_;
    return s;
  }
  if (candidates_.empty()) {
    s.spec.source = CenterOf(start_);
    return s;
  }
  const Cell node = candidates_[UniformInt(rng, 0, static_cast<int>(candidates_.size()) - 1)];
  s.spec.source = UniformPointInNode(node, rng);
  return s;
}

}  // namespace radsearch
