#include "server/common/proto_convert.h"

#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace radsearch::server {

absl::StatusOr<Area> AreaFromProto(const v1::Area& proto) {
  if (proto.width() < Area::kMinSide || proto.width() > Area::kMaxSide ||
      proto.height() < Area::kMinSide || proto.height() > Area::kMaxSide) {
    return absl::InvalidArgumentError(absl::StrCat("area is ", proto.width(), " x ", proto.height(),
                                                   " nodes; each side must be ", Area::kMinSide,
                                                   "..", Area::kMaxSide));
  }
  if (proto.walls_size() > proto.width() * proto.height()) {
    return absl::InvalidArgumentError("area lists more walls than it has nodes");
  }
  std::vector<Cell> walls;
  walls.reserve(static_cast<size_t>(proto.walls_size()));
  for (const v1::Cell& c : proto.walls()) walls.push_back(CellFromProto(c));
  return Area::FromWalls(proto.width(), proto.height(), walls);
}

v1::Area AreaToProto(const Area& area) {
  v1::Area proto;
  proto.set_width(area.width());
  proto.set_height(area.height());
  for (const Cell& c : area.Walls()) *proto.add_walls() = CellToProto(c);
  return proto;
}

v1::Cell CellToProto(Cell c) {
  v1::Cell proto;
  proto.set_x(c.x);
  proto.set_y(c.y);
  return proto;
}

std::optional<Move> MoveFromProto(v1::Move move) {
  switch (move) {
    case v1::MOVE_UP:
      return Move::kUp;
    case v1::MOVE_DOWN:
      return Move::kDown;
    case v1::MOVE_LEFT:
      return Move::kLeft;
    case v1::MOVE_RIGHT:
      return Move::kRight;
    default:
      return std::nullopt;
  }
}

v1::Move MoveToProto(Move move) {
  switch (move) {
    case Move::kUp:
      return v1::MOVE_UP;
    case Move::kDown:
      return v1::MOVE_DOWN;
    case Move::kLeft:
      return v1::MOVE_LEFT;
    case Move::kRight:
      return v1::MOVE_RIGHT;
  }
  return v1::MOVE_UNSPECIFIED;
}

Measurement MeasurementFromProto(const v1::Measurement& proto) {
  return {CellFromProto(proto.position()), proto.counts(), proto.dwell_seconds()};
}

v1::Measurement MeasurementToProto(const Measurement& m) {
  v1::Measurement proto;
  *proto.mutable_position() = CellToProto(m.position);
  proto.set_counts(m.counts);
  proto.set_dwell_seconds(m.dwell_seconds);
  return proto;
}

namespace {
double Finite(double v) { return std::isfinite(v) ? v : std::numeric_limits<double>::max(); }
double Infinite(double v) {
  return v == std::numeric_limits<double>::max() ? std::numeric_limits<double>::infinity() : v;
}
}  // namespace

v1::SourceEstimate EstimateToProto(const SourceEstimate& e) {
  v1::SourceEstimate proto;
  proto.set_x(e.position.x);
  proto.set_y(e.position.y);
  proto.set_intensity(e.intensity_cps);
  proto.set_sigma_x(Finite(e.sigma_x));
  proto.set_sigma_y(Finite(e.sigma_y));
  proto.set_sigma_intensity(Finite(e.sigma_intensity));
  proto.set_has_signal(e.has_signal);
  return proto;
}

SourceEstimate EstimateFromProto(const v1::SourceEstimate& proto) {
  SourceEstimate e;
  e.position = {proto.x(), proto.y()};
  e.intensity_cps = proto.intensity();
  e.sigma_x = Infinite(proto.sigma_x());
  e.sigma_y = Infinite(proto.sigma_y());
  e.sigma_intensity = Infinite(proto.sigma_intensity());
  e.has_signal = proto.has_signal();
  return e;
}

std::string JobStateName(v1::JobState state) {
  std::string name = v1::JobState_Name(state);
  const std::string prefix = "JOB_STATE_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  return absl::AsciiStrToLower(name);
}

}  // namespace radsearch::server
