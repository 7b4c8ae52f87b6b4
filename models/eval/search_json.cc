#include "models/eval/search_json.h"

#include <cmath>

namespace radsearch {
namespace {

nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

nlohmann::json EstimateToJson(const std::optional<SourceEstimate>& estimate) {
  if (!estimate || !estimate->has_signal) return nullptr;
  return {{"x", estimate->position.x},
          {"y", estimate->position.y},
          {"intensity", estimate->intensity_cps},
          {"sigma_x", Finite(estimate->sigma_x)},
          {"sigma_y", Finite(estimate->sigma_y)},
          {"sigma_intensity", Finite(estimate->sigma_intensity)}};
}

nlohmann::json PathToJson(const std::vector<Measurement>& path) {
  nlohmann::json out = nlohmann::json::array();
  for (const Measurement& m : path) {
    out.push_back({{"x", m.position.x}, {"y", m.position.y}, {"counts", m.counts}});
  }
  return out;
}

nlohmann::json SearchRecordToJson(const SearchRecord& record) {
  return {{"policy", record.policy},
          {"found", record.found},
          {"found_steps", record.found ? nlohmann::json(record.found_steps) : nlohmann::json()},
          {"stopped", record.stopped()},
          {"end", SearchEndName(record.end)},
          {"final_distance", record.final_distance},
          {"steps", record.steps},
          {"path", PathToJson(record.path)},
          {"estimate", EstimateToJson(record.estimate)}};
}

nlohmann::json EvaluationToJson(const EvaluationSummary& s) {
  nlohmann::json j = {{"episodes", s.episodes},
                      {"found", s.found},
                      {"failure_rate", s.failure_rate},
                      {"mean_steps", s.mean_steps},
                      {"mean_steps_found", s.mean_steps_found},
                      {"mean_oracle_steps", s.mean_oracle_steps},
                      {"mean_reward", s.mean_reward},
                      {"stopped", s.stopped},
                      {"stop_failure_rate", s.stop_failure_rate},
                      {"mean_search_steps", s.mean_search_steps},
                      {"mean_stop_steps", s.mean_stop_steps},
                      {"mean_stop_distance", s.mean_stop_distance},
                      {"wrong_stops", s.wrong_stops}};
  if (s.estimates > 0) {
    j["estimate_error"] = {{"with_signal", s.estimates_with_signal},
                           {"x", s.mean_error_x},
                           {"y", s.mean_error_y},
                           {"intensity", s.mean_error_intensity}};
  }
  return j;
}

nlohmann::json ExtraMovesToJson(const Area& area, const NodeExtraMoves& extra) {
  nlohmann::json searches = nlohmann::json::array();
  nlohmann::json mean = nlohmann::json::array();
  for (int y = 0; y < area.height(); ++y) {
    nlohmann::json searches_row = nlohmann::json::array();
    nlohmann::json mean_row = nlohmann::json::array();
    for (int x = 0; x < area.width(); ++x) {
      const size_t i = static_cast<size_t>(area.Index({x, y}));
      searches_row.push_back(extra.searches[i]);
      mean_row.push_back(extra.searches[i] > 0 ? nlohmann::json(extra.mean_extra[i]) : nullptr);
    }
    searches.push_back(searches_row);
    mean.push_back(mean_row);
  }
  return {{"searches", searches}, {"mean_extra_moves", mean}};
}

}  // namespace radsearch
