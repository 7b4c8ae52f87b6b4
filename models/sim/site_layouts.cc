#include "models/sim/site_layouts.h"

#include <algorithm>
#include <deque>
#include <random>

#include "absl/strings/str_cat.h"
#include "models/sim/random.h"

namespace radsearch {
namespace {

// The layout being drawn: one flag per node, row-major like Area::Index.
class Grid {
 public:
  Grid(int width, int height)
      : width_(width), height_(height), wall_(static_cast<size_t>(width) * height, 0) {}

  int width() const { return width_; }
  int height() const { return height_; }
  bool On(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  bool Wall(int x, int y) const { return wall_[Index(x, y)] != 0; }
  void Set(int x, int y, bool wall) {
    if (On(x, y)) wall_[Index(x, y)] = wall ? 1 : 0;
  }
  // Walls over x0..x1 x y0..y1 (clipped to the area).
  void Fill(int x0, int y0, int x1, int y1, bool wall) {
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) Set(x, y, wall);
    }
  }

  // Frees (0, 0) and walls every free node that cannot be reached from it.
  void KeepReachableFromTheCorner() {
    Set(0, 0, false);
    std::vector<char> seen(wall_.size(), 0);
    std::deque<std::pair<int, int>> queue{{0, 0}};
    seen[0] = 1;
    while (!queue.empty()) {
      const auto [x, y] = queue.front();
      queue.pop_front();
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int nx = x + dx;
        const int ny = y + dy;
        if (!On(nx, ny) || Wall(nx, ny) || seen[Index(nx, ny)]) continue;
        seen[Index(nx, ny)] = 1;
        queue.push_back({nx, ny});
      }
    }
    for (size_t i = 0; i < wall_.size(); ++i) {
      if (!seen[i]) wall_[i] = 1;
    }
  }

  absl::StatusOr<Area> ToArea() const {
    std::vector<Cell> walls;
    for (int y = 0; y < height_; ++y) {
      for (int x = 0; x < width_; ++x) {
        if (Wall(x, y)) walls.push_back({x, y});
      }
    }
    return Area::FromWalls(width_, height_, walls);
  }

 private:
  size_t Index(int x, int y) const { return static_cast<size_t>(y) * width_ + x; }

  int width_;
  int height_;
  std::vector<char> wall_;
};

int Uniform(std::mt19937_64& rng, int lo, int hi) {  // lo..hi, both included.
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}

void Obstacles(Grid& g, std::mt19937_64& rng, int count) {
  if (count < 0) {
    // 4-7 on 20 x 20 and larger, fewer on smaller areas (at least one).
    const double scale = std::min(1.0, g.width() * g.height() / 400.0);
    count = std::max(1, static_cast<int>(Uniform(rng, 4, 7) * scale + 0.5));
  }
  for (int placed = 0, tries = 0; placed < count && tries < 100 * count; ++tries) {
    const int w = Uniform(rng, 2, std::min(5, g.width() - 1));
    const int h = Uniform(rng, 2, std::min(5, g.height() - 1));
    const int x = Uniform(rng, 0, g.width() - w);
    const int y = Uniform(rng, 0, g.height() - h);
    if (x < 3 && y < 3) continue;  // Keeps the start corner open.
    g.Fill(x, y, x + w - 1, y + h - 1, true);
    ++placed;
  }
}

// One row of rooms over rows y0..y1 (bottom to top), right of the left corridor, entered
// through doors in row door_y (a wall row below or above them): walls the partitions and the
// door row, and cuts the doors.
void RoomRow(Grid& g, std::mt19937_64& rng, int y0, int y1, int door_y) {
  if (y1 < y0) return;
  g.Fill(2, y0, 2, y1, true);  // Apart from the left corridor.
  g.Fill(2, door_y, g.width() - 1, door_y, true);
  int left = 3;  // First column of the room.
  bool left_room_has_a_door = false;
  while (left < g.width()) {
    int right = left + Uniform(rng, 3, 8) - 1;
    if (g.width() - 1 - right < 3) right = g.width() - 1;  // No sliver at the end.
    if (right < g.width() - 1) g.Fill(right + 1, y0, right + 1, y1, true);
    // About one room in four opens only into the room on its left.
    if (left_room_has_a_door && Uniform(rng, 0, 3) == 0) {
      g.Set(left - 1, Uniform(rng, y0, y1), false);
      left_room_has_a_door = false;
    } else {
      g.Set(Uniform(rng, left, right), door_y, false);
      left_room_has_a_door = true;
    }
    left = right + 2;
  }
}

// Bands of 19 rows from the bottom: a corridor (2), a wall, rooms opening onto it (7), a back
// wall, rooms (7) opening onto the next band's corridor (or, at the top, into the rooms below),
// a wall; a corridor along the left edge joins the corridors.
void BuildingFloor(Grid& g, std::mt19937_64& rng) {
  const int top = g.height() - 1;
  for (int y0 = 0; y0 <= top; y0 += 19) {
    const int lower = y0 + 3;        // First row of the lower rooms.
    const int back = y0 + 10;        // The back wall between the two rows.
    const int upper_door = y0 + 18;  // The wall onto the next corridor.
    if (lower <= top) RoomRow(g, rng, lower, std::min(back - 1, top), y0 + 2);
    if (back <= top) g.Fill(2, back, g.width() - 1, back, true);
    if (back + 1 <= top) {
      const bool corridor_above = upper_door + 1 <= top;
      RoomRow(g, rng, back + 1, std::min(upper_door - 1, top), corridor_above ? upper_door : back);
      if (!corridor_above && upper_door <= top) {
        g.Fill(2, upper_door, g.width() - 1, upper_door, true);
      }
    }
  }
  g.Fill(0, 0, 1, top, false);  // The left corridor.
}

// Racks along x (rows y = 2, 5, 8, ...) broken by cross aisles.
void Warehouse(Grid& g, std::mt19937_64& rng) {
  std::vector<int> cross;  // First columns of the 2 m cross aisles.
  for (int x = 2 + Uniform(rng, 8, 12); x < g.width() - 2; x += 2 + Uniform(rng, 8, 12)) {
    cross.push_back(x);
  }
  for (int y = 2; y < g.height() - 1; y += 3) {
    g.Fill(2, y, g.width() - 1, y, true);
    for (const int x : cross) g.Fill(x, y, x + 1, y, false);
  }
}

}  // namespace

const char* SiteFamilyName(SiteFamily family) {
  switch (family) {
    case SiteFamily::kOpen:
      return "open";
    case SiteFamily::kObstacles:
      return "obstacles";
    case SiteFamily::kBuildingFloor:
      return "floor";
    case SiteFamily::kWarehouse:
      return "warehouse";
  }
  return "?";
}

std::vector<SiteFamily> AllSiteFamilies() {
  return {SiteFamily::kOpen, SiteFamily::kObstacles, SiteFamily::kBuildingFloor,
          SiteFamily::kWarehouse};
}

absl::StatusOr<SiteFamily> ParseSiteFamily(std::string_view name) {
  for (const SiteFamily f : AllSiteFamilies()) {
    if (name == SiteFamilyName(f)) return f;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("no site family '", std::string(name),
                   "'; the families are open, obstacles, floor and warehouse"));
}

absl::StatusOr<Area> GenerateSite(const SiteOptions& o) {
  for (const int side : {o.width, o.height}) {
    if (side < Area::kMinSide || side > Area::kMaxSide) {
      return absl::InvalidArgumentError(absl::StrCat("a site is ", Area::kMinSide, " to ",
                                                     Area::kMaxSide, " nodes a side, got ", o.width,
                                                     " x ", o.height));
    }
  }
  Grid g(o.width, o.height);
  std::mt19937_64 rng(DeriveSeed(o.seed, 0x517e0000u + static_cast<std::uint64_t>(o.family)));
  switch (o.family) {
    case SiteFamily::kOpen:
      break;
    case SiteFamily::kObstacles:
      Obstacles(g, rng, o.obstacles);
      break;
    case SiteFamily::kBuildingFloor:
      BuildingFloor(g, rng);
      break;
    case SiteFamily::kWarehouse:
      Warehouse(g, rng);
      break;
  }
  g.KeepReachableFromTheCorner();
  return g.ToArea();
}

}  // namespace radsearch
