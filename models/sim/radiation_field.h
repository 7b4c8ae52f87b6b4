// The radiation physics of the paper (section 2.1) with exact wall occlusion.
#ifndef RADSEARCH_MODELS_SIM_RADIATION_FIELD_H_
#define RADSEARCH_MODELS_SIM_RADIATION_FIELD_H_

#include <algorithm>

#include "models/sim/area.h"
#include "models/sim/geometry.h"

namespace radsearch {

// Squared distances below this floor (0.1 m) are raised to it, so that a source lying
// on a node does not give an infinite rate there: the detector has a finite size, and the
// paper's 1/d^2 model is not meant for d < 0.1 m.
inline constexpr double kMinSquaredDistance = 0.01;

// True when the straight segment from `from` to `to` passes through the interior of any
// wall node's unit square [x-0.5, x+0.5] x [y-0.5, y+0.5]. Touching an edge or a corner
// only, or running along an edge, does not block. The test is exact (segment clipping
// against each square, no sampling along the line).
bool SegmentBlocked(const Area& area, Point from, Point to);

// The geometric factor g with rate = background + intensity * g: 1 / max(d^2, floor)
// when the line of sight from the centre of node `detector` to `source` is clear, and 0
// when a wall blocks it.
double InverseSquareGain(const Area& area, Cell detector, Point source);
// The same with the line of sight known to be clear: 1 / max(d^2, floor) from `detector`
// (a node's centre).
inline double UnblockedGain(Point detector, Point source) {
  return 1.0 / std::max(SquaredDistance(detector, source), kMinSquaredDistance);
}

// lambda = b + I / d^2 (or b when blocked) for one source on one area. Holds a copy of
// the area; immutable and thread-safe.
class RadiationField {
 public:
  RadiationField(Area area, Point source, double intensity_cps, double background_cps)
      : area_(std::move(area)),
        source_(source),
        intensity_cps_(intensity_cps),
        background_cps_(background_cps) {}

  // Mean count rate (counts per second) at node `detector`.
  double Rate(Cell detector) const {
    return background_cps_ + intensity_cps_ * InverseSquareGain(area_, detector, source_);
  }

  const Area& area() const { return area_; }
  Point source() const { return source_; }
  double intensity_cps() const { return intensity_cps_; }
  double background_cps() const { return background_cps_; }

 private:
  Area area_;
  Point source_;
  double intensity_cps_;
  double background_cps_;
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_RADIATION_FIELD_H_
