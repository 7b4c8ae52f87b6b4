#include "models/estimate/source_plane.h"

#include <algorithm>
#include <cmath>

namespace radsearch {

SourcePosteriorOptions SourcePlane::PosteriorOptions() {
  SourcePosteriorOptions o;
  o.spacing = 0.25;  // 16 positions per node: a tenth of bayes' work.
  o.intensity_levels = 16;
  o.narrow_peaks = false;  // The shipped networks learned from planes of the levels' sum.
  return o;
}

void SourcePlane::Reset(const Area& area, double background_cps, double background_uncertainty) {
  SourcePosteriorOptions o = PosteriorOptions();
  o.background_cps = background_cps;
  o.background_uncertainty = background_uncertainty;
  posterior_.emplace(area, o);
  observed_ = 0;
  values_ready_ = false;
}

void SourcePlane::CatchUp(const SearchState& state) {
  const std::vector<Measurement>& h = state.history();
  for (; observed_ < h.size(); ++observed_) {
    posterior_->Observe(h[observed_]);
    values_ready_ = false;
  }
}

const std::vector<std::uint8_t>& SourcePlane::Values() {
  if (values_ready_) return values_;
  const std::vector<double>& mass = posterior_->NodeMass();
  const double top = *std::max_element(mass.begin(), mass.end());
  values_.assign(mass.size(), 0);
  if (top > 0.0) {
    for (size_t i = 0; i < mass.size(); ++i) {
      values_[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::sqrt(mass[i] / top)));
    }
  }
  values_ready_ = true;
  return values_;
}

void SourcePlane::WritePlane(const Area& area, const std::uint8_t* values, int out_width,
                             int out_height, float* out) {
  std::fill(out, out + static_cast<size_t>(out_width) * out_height, 0.0f);
  for (int y = 0; y < area.height(); ++y) {
    for (int x = 0; x < area.width(); ++x) {
      const std::uint8_t v = values ? values[area.Index({x, y})] : 0;
      out[(y + 1) * out_width + (x + 1)] = v * (1.0f / 255.0f);
    }
  }
}

void WriteNetworkInput(const SearchState& state, const std::uint8_t* source_values,
                       const NetworkInputShape& shape, float* out) {
  if (shape.planes != SourcePlane::kPlanes) {
    state.WriteNetworkInput(out, shape.width, shape.height, shape.planes);
    return;
  }
  state.WriteNetworkInput(out, shape.width, shape.height, SearchState::kLogRatePlanes);
  SourcePlane::WritePlane(
      state.area(), source_values, shape.width, shape.height,
      out + static_cast<size_t>(SearchState::kLogRatePlanes) * shape.width * shape.height);
}

}  // namespace radsearch
