// A raw request into the planner's session code: the input's first record is parsed as a
// StartSearchRequest and started (as PlannerService does), each later one as a Measurement
// and observed, then the search is ended. Records are [u16 length][bytes]. Any bytes are a
// search or a precise refusal, never a crash. Areas over 32 x 32 are left out (only to keep
// the run fast: bayes spends tens of milliseconds a move on 64 x 64).
#include <memory>

#include "models/sim/scenarios.h"
#include "server/common/proto_convert.h"
#include "server/planner/planner_service.h"
#include "server/planner/session_manager.h"
#include "tests/fuzz/fuzz_target.h"

namespace {

using radsearch::planner::ModelRegistry;
using radsearch::planner::SessionManager;

SessionManager& Sessions() {
  static ModelRegistry* registry = [] {
    ModelRegistry::Options o;
    o.store_dir = radsearch::PretrainedStoreDir();
    o.poll_seconds = 0;
    return ModelRegistry::Create(o)->release();
  }();
  static SessionManager* sessions = [] {
    SessionManager::Options o;
    o.sweep_seconds = 0;
    return new SessionManager(o, registry);
  }();
  return *sessions;
}

// The next [u16 length][bytes] record of `in`, which it consumes; false at the end.
bool NextRecord(std::string_view* in, std::string_view* record) {
  if (in->size() < 2) return false;
  const size_t n = static_cast<unsigned char>((*in)[0]) | static_cast<unsigned char>((*in)[1]) << 8;
  *record = in->substr(2, n);
  in->remove_prefix(std::min(in->size(), 2 + n));
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view in(reinterpret_cast<const char*>(data), size);
  std::string_view record;
  radsearch::v1::StartSearchRequest start;
  if (!NextRecord(&in, &record) || !start.ParseFromArray(record.data(), record.size())) return 0;
  if (start.area().width() > 32 || start.area().height() > 32) return 0;
  absl::StatusOr<radsearch::planner::StartParams> params =
      radsearch::planner::StartParamsFromProto(start);
  if (!params.ok()) return 0;
  params->owner = "fuzz";
  absl::StatusOr<radsearch::planner::StartResult> started = Sessions().StartSearch(*params);
  if (!started.ok()) return 0;
  for (int i = 0; i < 40 && NextRecord(&in, &record); ++i) {
    radsearch::v1::Measurement m;
    if (!m.ParseFromArray(record.data(), record.size())) continue;
    Sessions()
        .Observe(started->session_id, "fuzz", radsearch::server::MeasurementFromProto(m))
        .IgnoreError();
  }
  Sessions().EndSearch(started->session_id, "fuzz", true).IgnoreError();
  return 0;
}

namespace radsearch::fuzz {

namespace {

std::string Record(const std::string& bytes) {
  return std::string{static_cast<char>(bytes.size() & 0xff), static_cast<char>(bytes.size() >> 8)} +
         bytes;
}

std::string Search(const std::string& policy, const Area& area, int moves) {
  v1::StartSearchRequest r;
  *r.mutable_area() = server::AreaToProto(area);
  r.set_policy(policy);
  r.set_seed(3);
  std::string input = Record(r.SerializeAsString());
  for (int i = 0; i < moves; ++i) {
    v1::Measurement m;
    *m.mutable_position() = server::CellToProto({i / 2, 0});
    m.set_counts(20 + 7 * i);
    m.set_dwell_seconds(1.0);
    input += Record(m.SerializeAsString());
  }
  return input;
}

}  // namespace

std::vector<std::string> Seeds() {
  return {Search("dqn", Area::Empty(10, 10), 6), Search("bayes", OneWallArea(), 6),
          Search("gradient", Area::Empty(12, 7), 6), Search("uniform1", Area::Empty(10, 10), 3)};
}

}  // namespace radsearch::fuzz
