#include "server/common/proto_convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "models/sim/scenarios.h"

namespace radsearch::server {
namespace {

TEST(ProtoConvertTest, AreaRoundTrips) {
  const Area a = OneWallArea();
  absl::StatusOr<Area> back = AreaFromProto(AreaToProto(a));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, a);
  EXPECT_EQ(back->Hash(), a.Hash());
}

TEST(ProtoConvertTest, BadAreasAreInvalidArguments) {
  v1::Area p;
  p.set_width(1);
  p.set_height(10);
  EXPECT_TRUE(absl::IsInvalidArgument(AreaFromProto(p).status()));
  p.set_width(65);
  EXPECT_TRUE(absl::IsInvalidArgument(AreaFromProto(p).status()));
  p.set_width(10);
  *p.add_walls() = CellToProto({10, 3});
  EXPECT_TRUE(absl::IsInvalidArgument(AreaFromProto(p).status()));
  v1::Area full;
  full.set_width(2);
  full.set_height(2);
  for (int i = 0; i < 4; ++i) *full.add_walls() = CellToProto({i % 2, i / 2});
  EXPECT_TRUE(absl::IsInvalidArgument(AreaFromProto(full).status()));
  for (int i = 0; i < 10; ++i) *full.add_walls() = CellToProto({0, 0});
  EXPECT_TRUE(absl::IsInvalidArgument(AreaFromProto(full).status()));
}

TEST(ProtoConvertTest, JobStatesReadAsWords) {
  EXPECT_EQ(JobStateName(v1::JOB_STATE_QUEUED), "queued");
  EXPECT_EQ(JobStateName(v1::JOB_STATE_SUCCEEDED), "succeeded");
  EXPECT_EQ(JobStateName(v1::JOB_STATE_CANCELLED), "cancelled");
}

TEST(ProtoConvertTest, MovesRoundTripAndUnspecifiedIsNone) {
  for (Move m : kAllMoves) EXPECT_EQ(MoveFromProto(MoveToProto(m)), m);
  EXPECT_FALSE(MoveFromProto(v1::MOVE_UNSPECIFIED).has_value());
  EXPECT_FALSE(MoveFromProto(static_cast<v1::Move>(42)).has_value());
  EXPECT_EQ(MoveToProto(Move::kUp), v1::MOVE_UP);
  EXPECT_EQ(MoveToProto(Move::kLeft), v1::MOVE_LEFT);
}

TEST(ProtoConvertTest, MeasurementAndEstimateRoundTrip) {
  const Measurement m{{3, 4}, 123.0, 2.5};
  const Measurement back = MeasurementFromProto(MeasurementToProto(m));
  EXPECT_EQ(back.position, m.position);
  EXPECT_EQ(back.counts, m.counts);
  EXPECT_EQ(back.dwell_seconds, m.dwell_seconds);
  SourceEstimate e;
  e.position = {1.5, 2.5};
  e.intensity_cps = 900;
  e.sigma_x = 0.1;
  e.sigma_y = std::numeric_limits<double>::infinity();
  e.sigma_intensity = 20;
  e.has_signal = true;
  const v1::SourceEstimate p = EstimateToProto(e);
  EXPECT_TRUE(std::isfinite(p.sigma_y()));
  const SourceEstimate eb = EstimateFromProto(p);
  EXPECT_EQ(eb.position.x, 1.5);
  EXPECT_TRUE(std::isinf(eb.sigma_y));
  EXPECT_EQ(eb.sigma_x, 0.1);
  EXPECT_TRUE(eb.has_signal);
}

}  // namespace
}  // namespace radsearch::server
