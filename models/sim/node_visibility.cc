#include "models/sim/node_visibility.h"

#include <map>
#include <mutex>
#include <string>

#include "models/sim/radiation_field.h"

namespace radsearch {

NodeVisibility::NodeVisibility(const Area& area) {
  const int n = area.num_nodes();
  words_ = static_cast<size_t>((n + 63) / 64);
  bits_.assign(static_cast<size_t>(n) * words_, 0);
  auto set = [this](int a, int b) {
    bits_[static_cast<size_t>(a) * words_ + static_cast<size_t>(b >> 6)] |= std::uint64_t{1}
                                                                            << (b & 63);
  };
  // Whether the centre of `a` sees the corners of b's square (pulled in by kInset).
  constexpr double kInset = 0.05;
  constexpr double kReach = 0.5 - kInset;
  auto corners = [&area](Cell a, Cell b) {
    for (const double dx : {-kReach, kReach}) {
      for (const double dy : {-kReach, kReach}) {
        if (SegmentBlocked(area, CenterOf(a), {b.x + dx, b.y + dy})) return false;
      }
    }
    return true;
  };
  for (int a = 0; a < n; ++a) {
    const Cell ca = area.CellAt(a);
    if (area.IsWall(ca)) continue;
    set(a, a);
    for (int b = a + 1; b < n; ++b) {
      const Cell cb = area.CellAt(b);
      if (area.IsWall(cb) || SegmentBlocked(area, CenterOf(ca), CenterOf(cb))) continue;
      if (corners(ca, cb)) set(a, b);
      if (corners(cb, ca)) set(b, a);
    }
  }
}

std::shared_ptr<const NodeVisibility> NodeVisibility::For(const Area& area) {
  // Keyed by the layout itself; an entry lives while some caller holds its matrix. The
  // matrix is built outside the lock, so that areas of other layouts are not held up.
  static std::mutex mu;
  static std::map<std::string, std::weak_ptr<const NodeVisibility>> shared;
  const std::string key = area.ToLayoutText();
  {
    std::lock_guard<std::mutex> lock(mu);
    if (auto it = shared.find(key); it != shared.end()) {
      if (std::shared_ptr<const NodeVisibility> held = it->second.lock()) return held;
    }
  }
  auto made = std::make_shared<const NodeVisibility>(area);
  std::lock_guard<std::mutex> lock(mu);
  for (auto it = shared.begin(); it != shared.end();) {
    it = it->second.expired() ? shared.erase(it) : std::next(it);
  }
  std::weak_ptr<const NodeVisibility>& slot = shared[key];
  if (std::shared_ptr<const NodeVisibility> held = slot.lock()) return held;  // Built meanwhile.
  slot = made;
  return made;
}

}  // namespace radsearch
