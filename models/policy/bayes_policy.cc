#include "models/policy/bayes_policy.h"

#include <cmath>
#include <limits>

namespace radsearch {

absl::Status BayesPolicy::Reset(const Area& area, const SearchSetup&) {
  posterior_.emplace(area, options_.posterior);
  observed_ = 0;
  paths_.clear();
  paths_.resize(static_cast<size_t>(area.num_nodes()));
  return absl::OkStatus();
}

void BayesPolicy::CatchUp(const SearchState& state) {
  const std::vector<Measurement>& h = state.history();
  for (; observed_ < h.size(); ++observed_) posterior_->Observe(h[observed_]);
}

const ShortestPaths& BayesPolicy::PathsFrom(Cell node) {
  auto& slot = paths_[posterior_->area().Index(node)];
  if (!slot) slot = std::make_unique<ShortestPaths>(posterior_->area(), node);
  return *slot;
}

bool BayesPolicy::SourceReached(const SearchState& state) {
  CatchUp(state);
  return posterior_->NodeMass()[posterior_->area().Index(state.position())] >=
         options_.stop_probability;
}

std::optional<Move> BayesPolicy::NextMove(const SearchState& state) {
  CatchUp(state);
  const std::vector<double>& mass = posterior_->NodeMass();
  const Cell here = state.position();
  std::optional<Move> best;
  double best_score = std::numeric_limits<double>::infinity();
  for (Move m : kAllMoves) {
    const Cell n = Neighbor(here, m);
    if (!posterior_->area().IsFree(n)) continue;
    const ShortestPaths& d = PathsFrom(n);
    double expected = 0.0;
    for (int i = 0; i < posterior_->area().num_nodes(); ++i) {
      if (mass[i] == 0.0) continue;
      const int dist = d.Distance(posterior_->area().CellAt(i));
      expected += mass[i] * (dist < 0 ? 1000.0 : dist);  // Cut-off nodes cannot hold it.
    }
    double info = 0.0;
    if (options_.info_weight != 0.0) {
      double mean = 0.0;
      double var = 0.0;
      posterior_->PredictCounts(n, options_.dwell_seconds, &mean, &var);
      info = mean > 0.0 ? 0.5 * std::log1p(var / mean) : 0.0;
    }
    const double score = expected - options_.info_weight * info +
                         options_.revisit_penalty * state.MeasurementCount(n);
    if (score < best_score) {
      best_score = score;
      best = m;
    }
  }
  return best;
}

}  // namespace radsearch
