// The optional fifth network input plane: where the source probably is, from a coarse
// SourcePosterior of the measurements so far.
#ifndef RADSEARCH_MODELS_ESTIMATE_SOURCE_PLANE_H_
#define RADSEARCH_MODELS_ESTIMATE_SOURCE_PLANE_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "models/estimate/source_posterior.h"
#include "models/sim/area.h"
#include "models/sim/search_state.h"

namespace radsearch {

// The plane's value at a free node is sqrt(P(node) / max_n P(n)) of the posterior that
// the source's nearest node is that node, quantised to 0..255 (0 at walls and outside the
// area). The square root keeps the tails of a broad posterior visible; the scaling by
// the largest mass makes the plane independent of the area's size. The posterior is the
// one of policy `bayes` on a coarser grid (kPosterior): a model trained with this plane
// must be run with the same grid, so the grid is fixed here, not configurable.
class SourcePlane {
 public:
  // A network input with this plane after the search state's four
  // (SearchState::kLogRatePlanes) has this many planes.
  static constexpr int kPlanes = SearchState::kLogRatePlanes + 1;
  static SourcePosteriorOptions PosteriorOptions();

  // Starts over on `area`, with measurements over a background of `background_cps`, known
  // to within `background_uncertainty` (SourcePosteriorOptions::background_uncertainty; 0 =
  // exactly), in which case the posterior learns it from the counts.
  void Reset(const Area& area, double background_cps, double background_uncertainty = 0.0);
  // Adds the measurements of `state` not yet seen (the state must be the same search).
  void CatchUp(const SearchState& state);
  // Measurements taken in so far.
  size_t observed() const { return observed_; }
  // What its posterior holds now, and the most after `measurements` (requires Reset), bytes.
  std::int64_t MemoryBytes() const { return posterior_->MemoryBytes() + values_.capacity(); }
  std::int64_t MostBytes(int measurements) const {
    return SourcePosterior::MostBytes(posterior_->area(), posterior_->options(), measurements) +
           posterior_->area().num_nodes();
  }

  // Node values 0..255, row-major like Area::Index (requires Reset).
  const std::vector<std::uint8_t>& Values();
  // Whether the background was told only roughly (Reset's uncertainty above 0), and its
  // posterior mean in cps (the told one where it is known).
  bool LearnsBackground() const { return posterior_->options().background_uncertainty > 0.0; }
  double BackgroundMean() const { return posterior_->BackgroundMean(); }

  // Writes node values of `area` (row-major, area.num_nodes() of them) as one plane of
  // out_width x out_height floats in [0, 1], placed like SearchState::WriteNetworkInput
  // places the area; everything else 0 (and everything when `values` is null).
  static void WritePlane(const Area& area, const std::uint8_t* values, int out_width,
                         int out_height, float* out);

 private:
  std::optional<SourcePosterior> posterior_;
  size_t observed_ = 0;
  bool values_ready_ = false;
  std::vector<std::uint8_t> values_;
};

// The input plane counts a network may take: the search state's (SearchState::WritesPlanes)
// and SourcePlane::kPlanes.
constexpr bool NetworkPlanesSupported(int planes) {
  return SearchState::WritesPlanes(planes) || planes == SourcePlane::kPlanes;
}

// Writes a network input of `shape`: the search state's planes, then, when shape.planes is
// SourcePlane::kPlanes, the source plane from `source_values` (SourcePlane::Values of the
// same search; unused otherwise).
void WriteNetworkInput(const SearchState& state, const std::uint8_t* source_values,
                       const NetworkInputShape& shape, float* out);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_ESTIMATE_SOURCE_PLANE_H_
