#include "models/policy/uniform_policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "models/eval/search_runner.h"

namespace radsearch {
namespace {

// Runs a scan to its end and returns the visited nodes in order.
std::vector<Cell> RunScan(const Area& area, int level, Point source = {9, 9}) {
  UniformScanPolicy p("u", UniformScanPolicy::PaperScan(level));
  SearchOptions o;
  o.estimate = false;
  o.env.max_steps = 1000;
  absl::StatusOr<SearchRecord> r = RunSearch(area, {{0, 0}, source, 1000, 1}, p, 1, o);
  EXPECT_TRUE(r.ok()) << r.status();
  std::vector<Cell> cells;
  for (const Measurement& m : r->path) cells.push_back(m.position);
  return cells;
}

int CoverageRadius(const Area& area, const std::vector<Cell>& path) {
  int worst = 0;
  for (Cell c : area.FreeCells()) {
    int best = 1 << 20;
    for (Cell p : path) best = std::min(best, std::max(std::abs(c.x - p.x), std::abs(c.y - p.y)));
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(UniformPolicyTest, PaperLengthsOnTheEmptyArea) {
  const Area area = Area::Empty(10, 10);
  const int kMoves[] = {28, 37, 54};
  const int kRadius[] = {2, 2, 1};  // Chebyshev distance from any node to the path.
  for (int level = 1; level <= 3; ++level) {
    const std::vector<Cell> path = RunScan(area, level);
    EXPECT_EQ(static_cast<int>(path.size()) - 1, kMoves[level - 1]) << "U" << level;
    EXPECT_EQ(CoverageRadius(area, path), kRadius[level - 1]) << "U" << level;
    for (size_t i = 1; i < path.size(); ++i) EXPECT_EQ(ManhattanDistance(path[i - 1], path[i]), 1);
  }
}

TEST(UniformPolicyTest, EndsWhereTheStoppingRuleFiresElseRunsTheWholePattern) {
  const Area area = Area::Empty(10, 10);
  UniformScanPolicy p("uniform3", UniformScanPolicy::PaperScan(3));
  SearchOptions o;
  o.estimate = false;
  absl::StatusOr<SearchRecord> r = RunSearch(area, {{0, 0}, {1.2, 0.9}, 1000, 1}, p, 1, o);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->found);
  EXPECT_TRUE(r->stopped());
  EXPECT_EQ(r->final_node, (Cell{1, 1}));
  EXPECT_LT(r->steps, 54);
  absl::StatusOr<SearchRecord> none = RunSearch(area, {{0, 0}, {1.2, 0.9}, 0, 1}, p, 1, o);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->steps, 54);
  EXPECT_EQ(none->end, SearchEnd::kPolicyFinished);
  absl::StatusOr<SearchRecord> missed = RunSearch(area, {{0, 0}, {4.0, 8.0}, 1000, 1}, p, 1, o);
  ASSERT_TRUE(missed.ok());
  EXPECT_FALSE(missed->found);  // Row 8 lies between lanes 7 and 9.
}

TEST(UniformPolicyTest, KeepsLaneSpacingOnOtherSizesAndAroundWalls) {
  const Area wide = Area::Empty(20, 6);
  const std::vector<Cell> lanes =
      UniformScanPolicy::Waypoints(wide, UniformScanPolicy::PaperScan(3));
  std::set<int> rows;
  for (Cell c : lanes) rows.insert(c.y);
  EXPECT_EQ(rows, (std::set<int>{1, 3, 5}));

  const Area walls = *Area::FromLayoutFile(RADSEARCH_LAYOUT_DIR "/trap2.txt");
  for (int level = 1; level <= 3; ++level) {
    const std::vector<Cell> path = RunScan(walls, level);
    for (Cell c : path) EXPECT_TRUE(walls.IsFree(c)) << "U" << level;
    for (size_t i = 1; i < path.size(); ++i) EXPECT_EQ(ManhattanDistance(path[i - 1], path[i]), 1);
    // Every free lane node is visited.
    std::set<int> seen;
    for (Cell c : path) seen.insert(walls.Index(c));
    for (Cell c : UniformScanPolicy::Waypoints(walls, UniformScanPolicy::PaperScan(level))) {
      EXPECT_TRUE(seen.count(walls.Index(c))) << "U" << level << " " << c.x << "," << c.y;
    }
  }
}

// The farthest any node of an empty side x side area lies from the scan's lane nodes, metres.
double Reach(int side, int level) {
  const Area area = Area::Empty(side, side);
  const std::vector<Cell> lanes =
      UniformScanPolicy::Waypoints(area, UniformScanPolicy::PaperScan(level));
  double farthest = 0.0;
  for (const Cell c : area.FreeCells()) {
    double nearest = 1e9;
    for (const Cell w : lanes) nearest = std::min(nearest, std::hypot(c.x - w.x, c.y - w.y));
    farthest = std::max(farthest, nearest);
  }
  return farthest;
}

// Every scan covers an open area of any size as it covers the paper's 10 x 10: no node lies
// farther from its lanes (U1 2.83 m, U2 2.24 m, U3 1 m).
TEST(UniformPolicyTest, TheScansCoverAnyOpenAreaAsTheyCoverTenByTen) {
  const double expected[] = {0.0, 2.0 * std::sqrt(2.0), std::sqrt(5.0), 1.0};
  for (int level = 1; level <= 3; ++level) {
    EXPECT_NEAR(Reach(10, level), expected[level], 1e-9) << "U" << level;
    for (const int side : {20, 32, 64}) {
      EXPECT_LE(Reach(side, level), expected[level] + 1e-9) << "U" << level << " on " << side;
    }
  }
}

}  // namespace
}  // namespace radsearch
