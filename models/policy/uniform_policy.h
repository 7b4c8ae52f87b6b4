// The paper's uniform searches (appendix C.2): fixed zig-zag scans.
#ifndef RADSEARCH_MODELS_POLICY_UNIFORM_POLICY_H_
#define RADSEARCH_MODELS_POLICY_UNIFORM_POLICY_H_

#include <string>
#include <vector>

#include "models/policy/policy.h"
#include "models/sim/shortest_paths.h"

namespace radsearch {

// A boustrophedon scan over horizontal lanes. Lane k lies on row
// first_row + k * lane_spacing (while on the area) and spans columns first_col ..
// width - 1 - end_inset; even lanes run left to right, odd lanes right to left. The
// scan visits every free node of every lane in that order, walking between them by
// shortest paths around walls (lane nodes that are walls or cannot be reached are
// skipped), so it never walks into a wall and keeps its lane spacing on any area. It
// ignores the measurements and does not stop on the source's node.
//
// PaperScan(1..3) are U1..U3. On the empty 10 x 10 area they take 28, 37 and 54 moves,
// the paper's total search times:
//   U1: lanes 4 m apart, rows 1, 5, 9, columns 1..7:  2 + 3 * 6 + 2 * 4 = 28 moves
//   U2: lanes 3 m apart, rows 0, 3, 6, 9, columns 0..7:  4 * 7 + 3 * 3 = 37 moves
//   U3: lanes 2 m apart, rows 1, 3, 5, 7, 9, full width:  1 + 5 * 9 + 4 * 2 = 54 moves
// The insets of U1 and U2 are what makes their lengths match the paper's times. On an open
// area of any size no node lies farther from a lane node than on 10 x 10: 2.83 m (U1),
// 2.24 m (U2), 1 m (U3); walls skip lane nodes, and nodes beside them may lie farther.
class UniformScanPolicy final : public Policy {
 public:
  struct Options {
    int lane_spacing = 2;  // Rows between lanes, >= 1.
    int first_row = 0;     // Row of the first lane.
    int first_col = 0;     // First column of each lane.
    int end_inset = 0;     // Columns left out at the right end of each lane.
  };

  // U1, U2 or U3 (level 1, 2, 3).
  static Options PaperScan(int level);

  UniformScanPolicy(std::string name, Options options)
      : name_(std::move(name)), options_(options) {}

  std::string name() const override { return name_; }
  absl::Status Reset(const Area& area, const SearchSetup& setup) override;
  std::optional<Move> NextMove(const SearchState& state) override;
  bool StopsAtSource() const override { return false; }

  // The lane nodes in visiting order for `area` (walls removed); exposed for tests.
  static std::vector<Cell> Waypoints(const Area& area, const Options& options);

 private:
  std::string name_;
  Options options_;
  std::optional<Area> area_;
  std::vector<Cell> waypoints_;
  size_t next_ = 0;
  std::optional<ShortestPaths> paths_;  // To waypoints_[next_].
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_UNIFORM_POLICY_H_
