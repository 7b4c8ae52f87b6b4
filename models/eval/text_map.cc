#include "models/eval/text_map.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace radsearch {

std::string DrawSearchMap(const Area& area, const MapMarks& marks) {
  const int w = area.width();
  const int h = area.height();
  std::vector<char> grid(static_cast<size_t>(w) * h, '.');
  auto put = [&](Cell c, char ch) {
    if (area.InBounds(c)) grid[area.Index(c)] = ch;
  };
  for (Cell c : area.Walls()) put(c, '#');
  for (const Measurement& m : marks.path) put(m.position, 'o');
  if (!marks.path.empty()) {
    put(marks.path.front().position, 'S');
    put(marks.path.back().position, 'D');
  }
  if (marks.source) put(NearestNode(*marks.source), '*');
  if (marks.estimate && marks.estimate->has_signal) put(NearestNode(marks.estimate->position), 'E');

  std::string out;
  for (int y = h - 1; y >= 0; --y) {
    absl::StrAppendFormat(&out, "%3d ", y);
    for (int x = 0; x < w; ++x) {
      out.push_back(grid[area.Index({x, y})]);
      out.push_back(' ');
    }
    out.back() = '\n';
  }
  out += "    ";
  for (int x = 0; x < w; ++x) absl::StrAppendFormat(&out, "%-2d", x % 100);
  out += "\n    S start  D detector  o visited  # wall  * source  E estimate\n";
  return out;
}

std::string DrawExtraMovesMap(const Area& area, const NodeExtraMoves& extra) {
  std::string out;
  for (int y = area.height() - 1; y >= 0; --y) {
    absl::StrAppendFormat(&out, "%3d", y);
    for (int x = 0; x < area.width(); ++x) {
      const size_t i = static_cast<size_t>(area.Index({x, y}));
      if (!area.IsFree({x, y})) {
        out += "     #";
      } else if (extra.searches[i] == 0) {
        out += "     .";
      } else {
        absl::StrAppendFormat(&out, "%6.1f", extra.mean_extra[i]);
      }
    }
    out += "\n";
  }
  out += "   ";
  for (int x = 0; x < area.width(); ++x) absl::StrAppendFormat(&out, "%6d", x);
  out += "\n    mean extra moves by the source's node  # wall  . no source there\n";
  return out;
}

}  // namespace radsearch
