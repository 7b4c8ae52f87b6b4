// Which nodes of an area see all of each other's square from their centres.
#ifndef RADSEARCH_MODELS_SIM_NODE_VISIBILITY_H_
#define RADSEARCH_MODELS_SIM_NODE_VISIBILITY_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "models/sim/area.h"

namespace radsearch {

// A bit matrix over the area's nodes (Area::Index order): Sees(a, b) when neither is a wall
// and no wall blocks the segment from the centre of a to the centre of b nor to any of the
// four corners of b's square (pulled 0.05 m inwards): a detector at a has a line of sight to
// a source anywhere in b's square, short of a wall's corner poking into it. Not symmetric.
// N^2 bits, each row padded to whole words (2 MiB on 64 x 64); building it runs
// SegmentBlocked once per pair of free nodes and 8 times per pair that sees each other. Immutable
// after construction; thread-safe for reads.
class NodeVisibility {
 public:
  explicit NodeVisibility(const Area& area);

  // The matrix of `area`, shared by every caller asking for an area with the same walls
  // while any of them holds it (built on the first call; thread-safe).
  static std::shared_ptr<const NodeVisibility> For(const Area& area);

  bool Sees(int a, int b) const {
    return (bits_[static_cast<size_t>(a) * words_ + static_cast<size_t>(b >> 6)] >> (b & 63)) & 1u;
  }
  // Row a: bit b of word b / 64 is Sees(a, b).
  const std::uint64_t* Row(int a) const { return &bits_[static_cast<size_t>(a) * words_]; }
  std::int64_t MemoryBytes() const {
    return static_cast<std::int64_t>(bits_.capacity() * sizeof(std::uint64_t));
  }

 private:
  size_t words_ = 0;  // Per row.
  std::vector<std::uint64_t> bits_;
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_NODE_VISIBILITY_H_
