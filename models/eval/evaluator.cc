#include "models/eval/evaluator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "absl/strings/str_cat.h"

namespace radsearch {

EvaluationSummary Summarize(std::vector<EpisodeOutcome> outcomes) {
  EvaluationSummary s;
  s.episodes = static_cast<int>(outcomes.size());
  double steps = 0.0;
  double steps_found = 0.0;
  double oracle = 0.0;
  double reward = 0.0;
  double search_steps = 0.0;
  double stop_steps = 0.0;
  for (const EpisodeOutcome& o : outcomes) {
    steps += o.steps;
    search_steps += o.search_steps;
    if (o.stopped) {
      ++s.stopped;
      stop_steps += o.search_steps;
      s.mean_stop_distance += o.stop_distance;
      if (!o.stopped_on_source) ++s.wrong_stops;
    }
    oracle += o.oracle_steps;
    reward += o.total_reward;
    if (o.found) {
      ++s.found;
      steps_found += o.steps;
    }
    if (o.estimated) ++s.estimates;
    if (o.estimated && o.has_signal) {
      ++s.estimates_with_signal;
      s.mean_error_x += o.error_x;
      s.mean_error_y += o.error_y;
      s.mean_error_intensity += o.error_intensity;
    }
  }
  if (s.estimates_with_signal > 0) {
    s.mean_error_x /= s.estimates_with_signal;
    s.mean_error_y /= s.estimates_with_signal;
    s.mean_error_intensity /= s.estimates_with_signal;
  }
  if (s.episodes > 0) {
    s.failure_rate = 1.0 - static_cast<double>(s.found) / s.episodes;
    s.mean_steps = steps / s.episodes;
    s.mean_oracle_steps = oracle / s.episodes;
    s.mean_reward = reward / s.episodes;
    s.stop_failure_rate = 1.0 - static_cast<double>(s.stopped) / s.episodes;
    s.mean_search_steps = search_steps / s.episodes;
  }
  if (s.found > 0) s.mean_steps_found = steps_found / s.found;
  if (s.stopped > 0) {
    s.mean_stop_steps = stop_steps / s.stopped;
    s.mean_stop_distance /= s.stopped;
  }
  s.outcomes = std::move(outcomes);
  return s;
}

NodeExtraMoves ExtraMovesBySourceNode(const Area& area,
                                      const std::vector<EpisodeOutcome>& outcomes) {
  NodeExtraMoves m;
  m.searches.assign(static_cast<size_t>(area.num_nodes()), 0);
  m.mean_extra.assign(static_cast<size_t>(area.num_nodes()), 0.0);
  for (const EpisodeOutcome& o : outcomes) {
    if (!area.InBounds(o.source_node)) continue;
    const size_t i = static_cast<size_t>(area.Index(o.source_node));
    ++m.searches[i];
    m.mean_extra[i] += o.steps - o.oracle_steps;
  }
  for (size_t i = 0; i < m.searches.size(); ++i) {
    if (m.searches[i] > 0) m.mean_extra[i] /= m.searches[i];
  }
  return m;
}

absl::StatusOr<EvaluationSummary> Evaluate(const ScenarioGenerator& scenarios,
                                           const EvaluationOptions& options) {
  if (options.episodes < 1) return absl::InvalidArgumentError("episodes must be >= 1");
  const PolicyRegistry& registry = PolicyRegistry::Global();
  const int threads = std::clamp(options.threads, 1, options.episodes);
  std::vector<std::unique_ptr<Policy>> policies;
  for (int t = 0; t < threads; ++t) {
    absl::StatusOr<std::unique_ptr<Policy>> p =
        registry.Create(options.policy, options.policy_options);
    if (!p.ok()) return p.status();
    policies.push_back(*std::move(p));
  }

  SearchOptions search = options.search;
  if (!search.grids) search.grids = std::make_shared<CandidateGridCache>();
  std::vector<EpisodeOutcome> outcomes(options.episodes);
  std::vector<absl::Status> errors(options.episodes);
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  auto work = [&](Policy& policy) {
    for (int i = next++; i < options.episodes; i = next++) {
      const std::uint64_t episode_seed = DeriveSeed(options.seed, static_cast<std::uint64_t>(i));
      const Scenario sc = scenarios.Generate(episode_seed);
      SearchOptions episode_search = search;
      if (sc.background_cps) {  // The scene's own background, simulated and told.
        episode_search.env.background_cps = *sc.background_cps;
        episode_search.told_background_cps = 0.0;
      }
      absl::StatusOr<SearchRecord> r =
          RunSearch(sc.area, sc.spec, policy, DeriveSeed(episode_seed, 0x90), episode_search);
      if (r.ok()) {
        EpisodeOutcome& o = outcomes[i];
        o.found = r->found;
        o.steps = r->search_time();
        o.search_steps = r->steps;
        o.stopped = r->stopped();
        o.stopped_on_source = r->stopped() && r->final_node == NearestNode(sc.spec.source);
        o.stop_distance = r->final_distance;
        o.oracle_steps = r->oracle_steps;
        o.total_reward = r->total_reward;
        o.source_node = NearestNode(sc.spec.source);
        if (r->estimate) {
          o.estimated = true;
          o.has_signal = r->estimate->has_signal;
          o.error_x = std::abs(r->estimate->position.x - sc.spec.source.x);
          o.error_y = std::abs(r->estimate->position.y - sc.spec.source.y);
          o.error_intensity = sc.spec.intensity_cps > 0
                                  ? std::abs(r->estimate->intensity_cps - sc.spec.intensity_cps) /
                                        sc.spec.intensity_cps
                                  : 0.0;
        }
      } else {
        errors[i] = r.status();
      }
      ++done;
    }
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(work, std::ref(*policies[t]));
  if (options.progress) {
    std::thread main_worker(work, std::ref(*policies[0]));
    while (done.load() < options.episodes) {
      options.progress(done.load(), options.episodes);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    main_worker.join();
    options.progress(options.episodes, options.episodes);
  } else {
    work(*policies[0]);
  }
  for (std::thread& w : workers) w.join();
  for (int i = 0; i < options.episodes; ++i) {
    if (!errors[i].ok()) {
      return absl::Status(errors[i].code(), absl::StrCat("episode ", i, ": ", errors[i].message()));
    }
  }
  return Summarize(std::move(outcomes));
}

}  // namespace radsearch
