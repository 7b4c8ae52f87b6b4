// Seeded layouts of real-site families, of any size up to Area::kMaxSide a side: what the
// tests, the benchmarks, the experiments and training search besides the paper's areas.
#ifndef RADSEARCH_MODELS_SIM_SITE_LAYOUTS_H_
#define RADSEARCH_MODELS_SIM_SITE_LAYOUTS_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "models/sim/area.h"

namespace radsearch {

enum class SiteFamily {
  kOpen,       // No wall.
  kObstacles,  // 4-7 rectangular obstacles of 2-5 m a side (fewer on small areas).
  // Rows of rooms 7 m deep (less where the area is shallower), 3-8 m wide, each with a 1 m
  // door; a horizontal corridor 2 m wide between two rows of rooms, and a vertical one along
  // the left edge joining the corridors. About one room in four opens only into its
  // neighbour (a room behind a room).
  kBuildingFloor,
  // Racks 1 m deep along x with 2 m aisles between them, broken by cross aisles 2 m wide
  // every 8-12 m, and a clear aisle along the left and the bottom edges.
  kWarehouse,
};

// "open", "obstacles", "floor", "warehouse".
const char* SiteFamilyName(SiteFamily family);
// The family named (as SiteFamilyName); INVALID_ARGUMENT naming the families otherwise.
absl::StatusOr<SiteFamily> ParseSiteFamily(std::string_view name);
std::vector<SiteFamily> AllSiteFamilies();

struct SiteOptions {
  SiteFamily family = SiteFamily::kOpen;
  int width = 20;  // Area::kMinSide..Area::kMaxSide.
  int height = 20;
  std::uint64_t seed = 1;
  // kObstacles: this many obstacles (0 = none), or where negative as many as the family
  // draws.
  int obstacles = -1;
};

// The layout of `options`: the same seed gives the same area. The corner node (0, 0), where
// searches start, is free, and every free node can be reached from it (a free pocket that
// the walls shut off is made wall). INVALID_ARGUMENT for a size off the range.
absl::StatusOr<Area> GenerateSite(const SiteOptions& options);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_SITE_LAYOUTS_H_
