// The search area: a width x height grid of nodes, some of them walls.
#ifndef RADSEARCH_MODELS_SIM_AREA_H_
#define RADSEARCH_MODELS_SIM_AREA_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "models/sim/geometry.h"

namespace radsearch {

// An immutable grid of free and wall nodes. Cheap to copy (one byte a node).
// Thread-safe for concurrent reads.
class Area {
 public:
  static constexpr int kMinSide = 2;
  static constexpr int kMaxSide = 64;

  // Builds an area from a wall list. Fails when a side is outside [kMinSide, kMaxSide],
  // a wall lies off the area, or no node is free. Duplicate walls are allowed.
  static absl::StatusOr<Area> FromWalls(int width, int height, const std::vector<Cell>& walls);

  // Parses the layout text format: one line per row of nodes, the first line is the top
  // row (highest y), `.` a free node, `#` a wall. Trailing blank lines and '\r' are
  // ignored. Errors name the line and column (both 1-based) of the first problem.
  static absl::StatusOr<Area> FromLayoutText(std::string_view text);

  // Reads a layout file (see FromLayoutText); errors name the file.
  static absl::StatusOr<Area> FromLayoutFile(const std::string& path);

  // An empty area with no walls. Requires valid sides (checked).
  static Area Empty(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  int num_nodes() const { return width_ * height_; }

  bool InBounds(Cell c) const { return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_; }
  // True for a node on the area that is not a wall.
  bool IsFree(Cell c) const { return InBounds(c) && !wall_[Index(c)]; }
  // True for a wall node; false for nodes off the area.
  bool IsWall(Cell c) const { return InBounds(c) && wall_[Index(c)]; }

  // True when `p` lies on the area (inside the union of the node squares).
  bool Contains(Point p) const {
    return p.x >= -0.5 && p.y >= -0.5 && p.x < width_ - 0.5 && p.y < height_ - 0.5;
  }

  // Row-major index y * width + x; requires InBounds(c).
  int Index(Cell c) const { return c.y * width_ + c.x; }
  Cell CellAt(int index) const { return {index % width_, index / width_}; }

  const std::vector<Cell>& Walls() const { return walls_; }
  std::vector<Cell> FreeCells() const;
  int num_walls() const { return num_walls_; }

  // The layout text of this area (FromLayoutText(ToLayoutText()) == *this).
  std::string ToLayoutText() const;

  // A stable 64-bit hash of the size and wall set, as 16 hex digits; equal areas have equal
  // hashes. Used to tag models with the layouts they were tuned on, so its values must never
  // change: FNV-1a's step over the width, the height and a byte per node, from the same
  // non-standard offset basis as nn::Checksum64 (models/nn/binary_io.h).
  std::string Hash() const;

  friend bool operator==(const Area& a, const Area& b) {
    return a.width_ == b.width_ && a.height_ == b.height_ && a.wall_ == b.wall_;
  }

 private:
  Area(int width, int height, std::vector<std::uint8_t> wall);

  int width_ = 0;
  int height_ = 0;
  int num_walls_ = 0;
  std::vector<std::uint8_t> wall_;  // 1 for a wall node, row-major.
  std::vector<Cell> walls_;         // The wall nodes, row-major order.
};

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_AREA_H_
