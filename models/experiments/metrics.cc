#include "models/experiments/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "models/sim/random.h"

namespace radsearch::experiments {

double TrappedTime(const std::vector<Measurement>& path, const std::function<bool(Cell)>& trapped) {
  if (path.size() < 2) return 0.0;
  int in = 0;
  for (size_t i = 1; i < path.size(); ++i) in += trapped(path[i].position) ? 1 : 0;
  return static_cast<double>(in) / static_cast<double>(path.size() - 1);
}

Interval BootstrapMean(const std::vector<double>& values, double level, int resamples,
                       std::uint64_t seed) {
  Interval r;
  if (values.empty()) return r;
  const double n = static_cast<double>(values.size());
  r.mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  Rng rng = MakeRng(seed);
  std::uniform_int_distribution<size_t> pick(0, values.size() - 1);
  std::vector<double> means(static_cast<size_t>(std::max(1, resamples)));
  for (double& m : means) {
    double sum = 0.0;
    for (size_t i = 0; i < values.size(); ++i) sum += values[pick(rng)];
    m = sum / n;
  }
  std::sort(means.begin(), means.end());
  const double tail = 0.5 * (1.0 - level);
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(means.size() - 1);
    const size_t i = static_cast<size_t>(std::floor(pos));
    const size_t j = std::min(means.size() - 1, i + 1);
    return means[i] + (pos - static_cast<double>(i)) * (means[j] - means[i]);
  };
  r.lo = at(tail);
  r.hi = at(1.0 - tail);
  return r;
}

double FailureRate(const std::vector<bool>& found) {
  if (found.empty()) return 0.0;
  const auto failed = std::count(found.begin(), found.end(), false);
  return static_cast<double>(failed) / static_cast<double>(found.size());
}

}  // namespace radsearch::experiments
