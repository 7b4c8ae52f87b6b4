#include "models/sim/site_layouts.h"

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "models/sim/shortest_paths.h"

namespace radsearch {
namespace {

double WallShare(const Area& a) { return static_cast<double>(a.num_walls()) / a.num_nodes(); }

TEST(SiteLayoutsTest, EveryFamilyAndSizeStartsFreeAndReachesEveryFreeNode) {
  for (const SiteFamily f : AllSiteFamilies()) {
    for (const auto& [w, h] : {std::pair{10, 10}, {20, 20}, {32, 32}, {64, 64}, {24, 40}}) {
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        absl::StatusOr<Area> a = GenerateSite({f, w, h, seed});
        ASSERT_TRUE(a.ok()) << a.status();
        ASSERT_EQ(a->width(), w);
        ASSERT_EQ(a->height(), h);
        const std::string what = absl::StrCat(SiteFamilyName(f), " ", w, "x", h, " seed ", seed);
        ASSERT_TRUE(a->IsFree({0, 0})) << what;
        const ShortestPaths paths(*a, {0, 0});
        for (const Cell c : a->FreeCells()) {
          ASSERT_NE(paths.Distance(c), ShortestPaths::kUnreachable)
              << what << ": (" << c.x << ", " << c.y << ")\n"
              << a->ToLayoutText();
        }
        // Obstacles: 4-7 of at most 25 nodes each; floors and warehouses: walls everywhere.
        const double least = f == SiteFamily::kOpen        ? 0.0
                             : f == SiteFamily::kObstacles ? 8.0 / (w * h)
                                                           : 0.1;
        const double most = f == SiteFamily::kOpen ? 0.0 : 0.5;
        EXPECT_GE(WallShare(*a), least) << what;
        EXPECT_LE(WallShare(*a), most) << what;
      }
    }
  }
}

TEST(SiteLayoutsTest, TheSameSeedGivesTheSameSiteAndAnotherSeedAnother) {
  for (const SiteFamily f :
       {SiteFamily::kObstacles, SiteFamily::kBuildingFloor, SiteFamily::kWarehouse}) {
    const std::string one = GenerateSite({f, 32, 32, 7})->ToLayoutText();
    EXPECT_EQ(GenerateSite({f, 32, 32, 7})->ToLayoutText(), one) << SiteFamilyName(f);
    EXPECT_NE(GenerateSite({f, 32, 32, 8})->ToLayoutText(), one) << SiteFamilyName(f);
  }
}

// A floor's rooms are closed but for their doors: from the corridor, a room's far corner is
// reached only by a detour through its door, and some rooms open only into another room.
TEST(SiteLayoutsTest, AFloorHasClosedRoomsOffCorridors) {
  const Area a = *GenerateSite({SiteFamily::kBuildingFloor, 32, 32, 2});
  EXPECT_GT(WallShare(a), 0.15);
  // The corridors are free: the bottom two rows and the left two columns.
  for (int x = 0; x < 32; ++x) EXPECT_TRUE(a.IsFree({x, 0}) && a.IsFree({x, 1})) << x;
  for (int y = 0; y < 32; ++y) EXPECT_TRUE(a.IsFree({0, y}) && a.IsFree({1, y})) << y;
  // Row 2 walls the lower rooms off the corridor but for one door per room.
  int doors = 0;
  for (int x = 2; x < 32; ++x) doors += a.IsFree({x, 2}) ? 1 : 0;
  EXPECT_GE(doors, 2);
  EXPECT_LE(doors, 10);
  // Somewhere the walk is far longer than the straight line: a room entered by its door.
  const ShortestPaths paths(a, {0, 0});
  int detours = 0;
  for (const Cell c : a.FreeCells()) detours += paths.Distance(c) > c.x + c.y + 6 ? 1 : 0;
  EXPECT_GT(detours, 20);
  // Across seeds some room opens only into its neighbour: a door in a partition column.
  int behind = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Area f = *GenerateSite({SiteFamily::kBuildingFloor, 40, 20, seed});
    for (int y = 3; y <= 9; ++y) {
      for (int x = 4; x < 39; ++x) {
        // A door in a partition column: free, with walls above and below in that column.
        if (f.IsFree({x, y}) && f.IsWall({x, 2}) && f.IsFree({x - 1, y}) && f.IsFree({x + 1, y}) &&
            (y == 3 || f.IsWall({x, y - 1})) && (y == 9 || f.IsWall({x, y + 1}))) {
          ++behind;
        }
      }
    }
  }
  EXPECT_GT(behind, 0);
}

TEST(SiteLayoutsTest, AWarehouseHasRacksAndAisles) {
  const Area a = *GenerateSite({SiteFamily::kWarehouse, 32, 32, 1});
  for (int x = 0; x < 32; ++x) EXPECT_TRUE(a.IsFree({x, 0}) && a.IsFree({x, 1})) << x;
  int rack = 0;
  for (int x = 0; x < 32; ++x) rack += a.IsWall({x, 2}) ? 1 : 0;
  EXPECT_GT(rack, 20);  // A rack row broken by a cross aisle.
  EXPECT_LT(rack, 30);
  EXPECT_TRUE(a.IsFree({10, 3}) && a.IsFree({10, 4}));  // The aisle above it.
}

TEST(SiteLayoutsTest, AnObstacleCountCanBeGiven) {
  SiteOptions o{SiteFamily::kObstacles, 20, 20, 3};
  o.obstacles = 0;
  EXPECT_EQ(GenerateSite(o)->num_walls(), 0);
  o.obstacles = 1;
  const int one = GenerateSite(o)->num_walls();
  EXPECT_GE(one, 4);  // One rectangle of 2-5 m a side.
  EXPECT_LE(one, 25);
  o.obstacles = 7;
  EXPECT_GT(GenerateSite(o)->num_walls(), one);
}

TEST(SiteLayoutsTest, NamesAndBadOptions) {
  for (const SiteFamily f : AllSiteFamilies()) {
    EXPECT_EQ(*ParseSiteFamily(SiteFamilyName(f)), f);
  }
  const absl::Status bad = ParseSiteFamily("castle").status();
  EXPECT_TRUE(absl::IsInvalidArgument(bad));
  EXPECT_NE(bad.message().find("open, obstacles, floor and warehouse"), std::string::npos) << bad;
  EXPECT_TRUE(absl::IsInvalidArgument(GenerateSite({SiteFamily::kOpen, 65, 20, 1}).status()));
  EXPECT_TRUE(absl::IsInvalidArgument(GenerateSite({SiteFamily::kOpen, 20, 1, 1}).status()));
}

}  // namespace
}  // namespace radsearch
