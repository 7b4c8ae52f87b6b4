#include "models/sim/radiation_field.h"

#include <algorithm>
#include <cmath>

namespace radsearch {
namespace {

// Clips the segment a + t (b - a), t in [0, 1], to the closed box [lo, hi] (Liang-Barsky).
// Returns false when it misses the box; otherwise [t0, t1] is the part inside.
bool ClipToBox(Point a, Point b, Point lo, Point hi, double* t0, double* t1) {
  double enter = 0.0;
  double leave = 1.0;
  const double d[2] = {b.x - a.x, b.y - a.y};
  const double start[2] = {a.x, a.y};
  const double low[2] = {lo.x, lo.y};
  const double high[2] = {hi.x, hi.y};
  for (int axis = 0; axis < 2; ++axis) {
    if (d[axis] == 0.0) {
      if (start[axis] < low[axis] || start[axis] > high[axis]) return false;
      continue;
    }
    double ta = (low[axis] - start[axis]) / d[axis];
    double tb = (high[axis] - start[axis]) / d[axis];
    if (ta > tb) std::swap(ta, tb);
    enter = std::max(enter, ta);
    leave = std::min(leave, tb);
    if (enter > leave) return false;
  }
  *t0 = enter;
  *t1 = leave;
  return true;
}

// True when the segment passes through the open square of side 1 centred on `c`. A chord
// of a convex polygon either lies in one edge or has its relative interior inside the
// open polygon, so testing the midpoint of the clipped chord is exact.
bool CrossesOpenSquare(Point a, Point b, Cell c) {
  const Point lo{c.x - 0.5, c.y - 0.5};
  const Point hi{c.x + 0.5, c.y + 0.5};
  double t0 = 0.0;
  double t1 = 0.0;
  if (!ClipToBox(a, b, lo, hi, &t0, &t1)) return false;
  if (!(t1 > t0)) return false;  // A single touching point (a corner or an end).
  const double tm = 0.5 * (t0 + t1);
  const double mx = a.x + tm * (b.x - a.x);
  const double my = a.y + tm * (b.y - a.y);
  constexpr double kEps = 1e-12;
  return std::abs(mx - c.x) < 0.5 - kEps && std::abs(my - c.y) < 0.5 - kEps;
}

}  // namespace

bool SegmentBlocked(const Area& area, Point from, Point to) {
  if (area.num_walls() == 0) return false;
  // Only squares that meet the segment can block it: column by column, the rows that the
  // segment's part inside the column spans (widened by a hair, since CrossesOpenSquare
  // decides exactly). The cost grows with the segment's length, not with the walls.
  const double xl = std::min(from.x, to.x);
  const double xh = std::max(from.x, to.x);
  const int x0 = std::max(0, static_cast<int>(std::floor(xl + 0.5)));
  const int x1 = std::min(area.width() - 1, static_cast<int>(std::floor(xh + 0.5)));
  const double dx = to.x - from.x;
  constexpr double kHair = 1e-9;
  for (int x = x0; x <= x1; ++x) {
    double ya = from.y;
    double yb = to.y;
    if (dx != 0.0) {
      const double xa = std::max(xl, x - 0.5);
      const double xb = std::min(xh, x + 0.5);
      ya = from.y + (xa - from.x) / dx * (to.y - from.y);
      yb = from.y + (xb - from.x) / dx * (to.y - from.y);
    }
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min(ya, yb) - kHair + 0.5)));
    const int y1 =
        std::min(area.height() - 1, static_cast<int>(std::floor(std::max(ya, yb) + kHair + 0.5)));
    for (int y = y0; y <= y1; ++y) {
      const Cell c{x, y};
      if (area.IsWall(c) && CrossesOpenSquare(from, to, c)) return true;
    }
  }
  return false;
}

double InverseSquareGain(const Area& area, Cell detector, Point source) {
  const Point d = CenterOf(detector);
  if (SegmentBlocked(area, d, source)) return 0.0;
  return UnblockedGain(d, source);
}

}  // namespace radsearch
