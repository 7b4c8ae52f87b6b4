#include "models/policy/detector_window.h"

#include <algorithm>
#include <cmath>

namespace radsearch {
namespace {

// Floor division for the cell of a (possibly negative) offset.
int FloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

void DetectorWindow::Write(const SearchState& state, const std::vector<double>& node_mass,
                           double background_cps, int side, int cell, float* out) {
  const Area& area = state.area();
  const int plane = side * side;
  std::fill(out, out + kPlanes * plane, 0.0f);
  const Cell here = state.position();
  const int half = side / 2;
  const float signal_scale = static_cast<float>(1.0 / std::log1p(kSignalTop));
  const bool has_mass = !node_mass.empty();
  double top = 0.0;
  if (has_mass) top = *std::max_element(node_mass.begin(), node_mass.end());

  // Fine planes: walls everywhere first, then the area's nodes in the window.
  std::fill(out, out + plane, 1.0f);
  float* coarse = out + 4 * plane;
  // The coarse planes first hold sums (node counts, cell masses), scaled at the end.
  for (int y = 0; y < area.height(); ++y) {
    const int dy = y - here.y;
    const int cj = std::clamp(FloorDiv(dy + cell / 2, cell) + half, 0, side - 1);
    const int fj = dy + half;
    for (int x = 0; x < area.width(); ++x) {
      const Cell c{x, y};
      if (!area.IsFree(c)) continue;
      const int dx = x - here.x;
      const int ci = std::clamp(FloorDiv(dx + cell / 2, cell) + half, 0, side - 1);
      const int fi = dx + half;
      const bool in_window = fi >= 0 && fi < side && fj >= 0 && fj < side;
      const int n = state.MeasurementCount(c);
      float signal = 0.0f;
      if (n > 0) {
        const double net = std::max(0.0, state.MeanRate(c) - background_cps);
        signal =
            std::min(1.0f, static_cast<float>(std::log1p(net / background_cps)) * signal_scale);
      }
      const int k = cj * side + ci;
      coarse[k] += 1.0f;
      if (n > 0) coarse[plane + k] += 1.0f;
      coarse[2 * plane + k] = std::max(coarse[2 * plane + k], signal);
      const double mass = has_mass ? node_mass[static_cast<size_t>(area.Index(c))] : 0.0;
      coarse[3 * plane + k] += static_cast<float>(mass);
      if (!in_window) continue;
      const int f = fj * side + fi;
      out[f] = 0.0f;
      out[plane + f] = static_cast<float>(std::min(n, 4)) / 4.0f;
      out[2 * plane + f] = signal;
      if (top > 0.0) out[3 * plane + f] = static_cast<float>(std::sqrt(mass / top));
    }
  }
  const float per_cell = 1.0f / static_cast<float>(cell * cell);
  float cell_top = 0.0f;
  for (int k = 0; k < plane; ++k) cell_top = std::max(cell_top, coarse[3 * plane + k]);
  for (int k = 0; k < plane; ++k) {
    coarse[k] = std::min(1.0f, coarse[k] * per_cell);
    coarse[plane + k] = std::min(1.0f, coarse[plane + k] * per_cell);
    coarse[3 * plane + k] = cell_top > 0.0f ? std::sqrt(coarse[3 * plane + k] / cell_top) : 0.0f;
  }
}

}  // namespace radsearch
