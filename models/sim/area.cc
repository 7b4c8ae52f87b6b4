#include "models/sim/area.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace radsearch {
namespace {

absl::Status CheckSides(int width, int height) {
  if (width < Area::kMinSide || width > Area::kMaxSide || height < Area::kMinSide ||
      height > Area::kMaxSide) {
    return absl::InvalidArgumentError(absl::StrCat("area is ", width, " x ", height,
                                                   " nodes; each side must be ", Area::kMinSide,
                                                   "..", Area::kMaxSide));
  }
  return absl::OkStatus();
}

}  // namespace

Area::Area(int width, int height, std::vector<std::uint8_t> wall)
    : width_(width), height_(height), wall_(std::move(wall)) {
  for (int i = 0; i < num_nodes(); ++i) {
    if (wall_[i]) walls_.push_back(CellAt(i));
  }
  num_walls_ = static_cast<int>(walls_.size());
}

Area Area::Empty(int width, int height) {
  absl::StatusOr<Area> area = FromWalls(width, height, {});
  if (!area.ok()) {
    std::fprintf(stderr, "Area::Empty: %s\n", area.status().ToString().c_str());
    std::abort();
  }
  return *std::move(area);
}

absl::StatusOr<Area> Area::FromWalls(int width, int height, const std::vector<Cell>& walls) {
  if (absl::Status s = CheckSides(width, height); !s.ok()) return s;
  std::vector<std::uint8_t> grid(static_cast<size_t>(width) * height, 0);
  for (Cell c : walls) {
    if (c.x < 0 || c.y < 0 || c.x >= width || c.y >= height) {
      return absl::InvalidArgumentError(
          absl::StrCat("wall (", c.x, ", ", c.y, ") lies off the ", width, " x ", height, " area"));
    }
    grid[static_cast<size_t>(c.y) * width + c.x] = 1;
  }
  Area area(width, height, std::move(grid));
  if (area.num_walls_ == area.num_nodes()) {
    return absl::InvalidArgumentError("area has no free node");
  }
  return area;
}

absl::StatusOr<Area> Area::FromLayoutText(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    pos = end + 1;
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  if (lines.empty()) return absl::InvalidArgumentError("layout is empty");

  const int height = static_cast<int>(lines.size());
  const int width = static_cast<int>(lines[0].size());
  if (height > kMaxSide || width > kMaxSide) {
    return absl::InvalidArgumentError(absl::StrCat("layout is too large: ", width, " x ", height,
                                                   " nodes (at most ", kMaxSide, " x ", kMaxSide,
                                                   ")"));
  }
  std::vector<Cell> walls;
  bool any_free = false;
  for (int row = 0; row < height; ++row) {
    std::string_view line = lines[row];
    if (static_cast<int>(line.size()) != width) {
      return absl::InvalidArgumentError(
          absl::StrCat("line ", row + 1, ", column ", std::min<int>(line.size(), width) + 1,
                       ": row has ", line.size(), " nodes, the first row has ", width));
    }
    for (int col = 0; col < width; ++col) {
      const char ch = line[col];
      const Cell cell{col, height - 1 - row};
      if (ch == '#') {
        walls.push_back(cell);
      } else if (ch == '.') {
        any_free = true;
      } else {
        std::string shown = (ch >= 0x20 && ch < 0x7f) ? std::string(1, ch)
                                                      : absl::StrCat("\\x", absl::Hex(ch & 0xff));
        return absl::InvalidArgumentError(absl::StrCat("line ", row + 1, ", column ", col + 1,
                                                       ": unknown character '", shown,
                                                       "' (use '.' for free, '#' for wall)"));
      }
    }
  }
  if (width < kMinSide || height < kMinSide) {
    return absl::InvalidArgumentError(absl::StrCat("layout is too small: ", width, " x ", height,
                                                   " nodes (at least ", kMinSide, " x ", kMinSide,
                                                   ")"));
  }
  if (!any_free) return absl::InvalidArgumentError("layout has no free node");
  return FromWalls(width, height, walls);
}

absl::StatusOr<Area> Area::FromLayoutFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read layout file '", path, "'"));
  std::ostringstream text;
  text << in.rdbuf();
  absl::StatusOr<Area> area = FromLayoutText(text.str());
  if (!area.ok()) {
    return absl::Status(area.status().code(), absl::StrCat(path, ": ", area.status().message()));
  }
  return area;
}

std::vector<Cell> Area::FreeCells() const {
  std::vector<Cell> out;
  for (int i = 0; i < num_nodes(); ++i) {
    if (!wall_[i]) out.push_back(CellAt(i));
  }
  return out;
}

std::string Area::ToLayoutText() const {
  std::string out;
  out.reserve(static_cast<size_t>(width_ + 1) * height_);
  for (int y = height_ - 1; y >= 0; --y) {
    for (int x = 0; x < width_; ++x) out.push_back(wall_[Index({x, y})] ? '#' : '.');
    out.push_back('\n');
  }
  return out;
}

std::string Area::Hash() const {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](std::uint8_t byte) {
    h ^= byte;
    h *= 1099511628211ULL;
  };
  mix(static_cast<std::uint8_t>(width_));
  mix(static_cast<std::uint8_t>(height_));
  for (std::uint8_t w : wall_) mix(w);
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace radsearch
