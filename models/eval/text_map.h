// Text drawings of an area and a search, for terminals.
#ifndef RADSEARCH_MODELS_EVAL_TEXT_MAP_H_
#define RADSEARCH_MODELS_EVAL_TEXT_MAP_H_

#include <optional>
#include <string>
#include <vector>

#include "models/estimate/ml_estimator.h"
#include "models/eval/evaluator.h"
#include "models/sim/area.h"
#include "models/sim/search_state.h"

namespace radsearch {

struct MapMarks {
  std::vector<Measurement> path;  // Visited nodes; the first is the start.
  std::optional<Point> source;    // The true source, when known.
  std::optional<SourceEstimate> estimate;
};

// The area with the top row first, two characters per node:
//   '#' wall, '.' free, 'o' visited, 'S' start, 'D' detector (last node),
//   '*' true source's node, 'E' estimated source's node (shown only with a signal).
// Later marks win where they meet (E over * over D over S over o). Row and column
// numbers frame the map, and a legend line follows it.
std::string DrawSearchMap(const Area& area, const MapMarks& marks);

// The mean extra moves per source node (ExtraMovesBySourceNode), top row first, six
// characters per node: '#' a wall, '.' no search had its source there.
std::string DrawExtraMovesMap(const Area& area, const NodeExtraMoves& extra);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_EVAL_TEXT_MAP_H_
