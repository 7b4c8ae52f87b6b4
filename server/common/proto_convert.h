// Proto messages to models/ types and back, in one place for servers and clients.
#ifndef RADSEARCH_SERVER_COMMON_PROTO_CONVERT_H_
#define RADSEARCH_SERVER_COMMON_PROTO_CONVERT_H_

#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "models/estimate/ml_estimator.h"
#include "models/sim/area.h"
#include "models/sim/search_state.h"
#include "radsearch/v1/radsearch.pb.h"

namespace radsearch::server {

// INVALID_ARGUMENT names the problem (sides, a wall off the area, no free node).
absl::StatusOr<Area> AreaFromProto(const v1::Area& proto);
v1::Area AreaToProto(const Area& area);

inline Cell CellFromProto(const v1::Cell& c) { return {c.x(), c.y()}; }
v1::Cell CellToProto(Cell c);

// nullopt for MOVE_UNSPECIFIED or an unknown value.
std::optional<Move> MoveFromProto(v1::Move move);

// Succeeded, failed or cancelled: a job in one of these states changes no more.
inline bool JobEnded(v1::JobState s) {
  return s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED || s == v1::JOB_STATE_CANCELLED;
}
v1::Move MoveToProto(Move move);

// "queued", "running", "succeeded", "failed", "cancelled": as users read a job's state.
std::string JobStateName(v1::JobState state);

Measurement MeasurementFromProto(const v1::Measurement& proto);
v1::Measurement MeasurementToProto(const Measurement& m);

// Infinite sigmas become the largest double (JSON and proto readers cope better).
v1::SourceEstimate EstimateToProto(const SourceEstimate& estimate);
SourceEstimate EstimateFromProto(const v1::SourceEstimate& proto);

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_PROTO_CONVERT_H_
