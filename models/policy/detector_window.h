// The input of a network with the detector-window view (nn::InputView::kDetectorWindow):
// what the search knows, seen from the detector, the same way on every area size.
#ifndef RADSEARCH_MODELS_POLICY_DETECTOR_WINDOW_H_
#define RADSEARCH_MODELS_POLICY_DETECTOR_WINDOW_H_

#include <vector>

#include "models/sim/search_state.h"

namespace radsearch {

// Planes of side x side values (row j, column i; plane after plane), with the detector's
// node at column side / 2 and row side / 2. The first four show the nodes around it one by
// one, the node at offset (i - side / 2, j - side / 2) from the detector:
//   0 wall: 1 at a wall or off the area, else 0
//   1 visits: the node's measurements, min(n, 4) / 4
//   2 signal: at a measured node, log(1 + net / b) / log(1 + kSignalTop), clipped to 1,
//     net = max(0, mean rate - b): the counts above the background b, relative to it
//   3 source: sqrt(mass / top) of the posterior that the source's node is this node, top
//     the largest node mass on the whole area (so a window far from the likely source is
//     dim)
// The last four show cells of `cell` x `cell` nodes, the cell at column i covering node
// offsets cell * (i - side / 2) - cell / 2 up to cell more; nodes beyond the outer cells
// count in the outer cells, so the whole area is in view from anywhere:
//   4 free: the cell's free nodes / cell^2 (clipped to 1 in the outer cells)
//   5 visited: its measured nodes / cell^2 (clipped likewise)
//   6 signal: the largest of plane 2 over its nodes
//   7 source: sqrt(mass / top) of the cell's posterior mass, top the largest cell's
// The values depend on the area only through what the planes show: an area and the same
// area inside a larger one walled off beyond it give the same planes, and a network reading
// them the same Q-values. Cost O(area nodes + side^2), no allocation.
struct DetectorWindow {
  static constexpr int kPlanes = 8;
  static constexpr double kSignalTop = 1e4;

  // `node_mass`: per node of state.area() (Area::Index order), the posterior probability of
  // the source's node, any scale (zeros = no posterior, planes 3 and 7 stay 0);
  // `background_cps` > 0. Writes kPlanes * side * side floats to `out`; requires
  // state.started().
  static void Write(const SearchState& state, const std::vector<double>& node_mass,
                    double background_cps, int side, int cell, float* out);
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_POLICY_DETECTOR_WINDOW_H_
