#include "models/policy/gradient_policy.h"

#include <cmath>
#include <limits>

namespace radsearch {

std::vector<PolicySetting> GradientPolicy::Settings() {
  return {{"q", "softmax temperature, above 0 (default: 0.16 without walls, 0.35 with)",
           PolicySetting::Kind::kNumber, 1e-6, 1e6}};
}

GradientPolicy::Options GradientPolicy::OptionsFrom(const PolicySettings& given) {
  Options o;
  o.q = SettingOf(given, "q");
  return o;
}

absl::Status GradientPolicy::Reset(const Area& area, const SearchSetup& setup) {
  q_ = options_.q.value_or(area.num_walls() > 0 ? kPaperQWalls : kPaperQNoWalls);
  rng_ = MakeRng(setup.seed, 0x9d);
  return absl::OkStatus();
}

std::array<double, kNumMoves> GradientPolicy::Gradients(const SearchState& state) {
  std::array<double, kNumMoves> g{};
  const Cell c = state.position();
  const double max_rate = state.MaxMeanRate();
  const double scale = max_rate > 0.0 ? 1.0 / max_rate : 0.0;
  auto m = [&](Cell n) { return state.MeanRate(n) * scale; };
  for (Move d : kAllMoves) {
    const Cell ahead = Neighbor(c, d);
    const Cell behind = Neighbor(c, Opposite(d));
    double value = 0.0;
    if (!state.area().IsFree(ahead)) {
      value = std::numeric_limits<double>::quiet_NaN();
    } else if (state.Visited(ahead)) {
      value = m(ahead) - m(c);
    } else if (state.Visited(behind)) {
      value = m(c) - m(behind);
    }
    g[static_cast<int>(d)] = value;
  }
  return g;
}

std::optional<Move> GradientPolicy::NextMove(const SearchState& state) {
  const std::array<double, kNumMoves> g = Gradients(state);
  double top = -std::numeric_limits<double>::infinity();
  for (double v : g) {
    if (!std::isnan(v)) top = std::max(top, v / q_);
  }
  if (!std::isfinite(top)) return std::nullopt;  // Walled in on all four sides.
  std::array<double, kNumMoves> weight{};
  double total = 0.0;
  for (int i = 0; i < kNumMoves; ++i) {
    weight[i] = std::isnan(g[i]) ? 0.0 : std::exp(g[i] / q_ - top);
    total += weight[i];
  }
  double u = UniformReal(rng_, 0.0, total);
  for (int i = 0; i < kNumMoves; ++i) {
    if (weight[i] == 0.0) continue;
    if (u < weight[i]) return static_cast<Move>(i);
    u -= weight[i];
  }
  for (int i = kNumMoves - 1; i >= 0; --i) {
    if (weight[i] > 0.0) return static_cast<Move>(i);
  }
  return std::nullopt;
}

}  // namespace radsearch
