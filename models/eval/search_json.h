// The JSON forms of searches and evaluations: a contract that outside scripts rely on
// (radsearch-lab simulate/evaluate --json, radsearch search --json).
#ifndef RADSEARCH_MODELS_EVAL_SEARCH_JSON_H_
#define RADSEARCH_MODELS_EVAL_SEARCH_JSON_H_

#include <nlohmann/json.hpp>
#include <optional>

#include "models/estimate/ml_estimator.h"
#include "models/eval/evaluator.h"
#include "models/eval/search_runner.h"

namespace radsearch {

// {"x","y","intensity","sigma_x","sigma_y","sigma_intensity"} or null when the data hold
// no source signal. Infinite sigmas are written as null.
nlohmann::json EstimateToJson(const std::optional<SourceEstimate>& estimate);

// [{"x","y","counts"}...]: the measurements in order, the start's first.
nlohmann::json PathToJson(const std::vector<Measurement>& path);

// {"policy","found","steps","path","estimate"}: the path as PathToJson writes it, the first
// entry the start measurement, then one per move.
nlohmann::json SearchRecordToJson(const SearchRecord& record);

// {"episodes","found","failure_rate","mean_steps","mean_steps_found","mean_oracle_steps",
//  "mean_reward"}, plus "estimate_error": {"with_signal","x","y","intensity"} (mean absolute
// errors in metres and the mean relative intensity error, over estimates with a signal)
// when the evaluation estimated.
nlohmann::json EvaluationToJson(const EvaluationSummary& summary);

// {"searches":[[...]...],"mean_extra_moves":[[...]...]} of ExtraMovesBySourceNode, indexed
// [y][x] (row 0 first); mean_extra_moves is null where no search had its source.
nlohmann::json ExtraMovesToJson(const Area& area, const NodeExtraMoves& extra);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_EVAL_SEARCH_JSON_H_
