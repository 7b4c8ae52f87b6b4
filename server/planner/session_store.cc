#include "server/planner/session_store.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "server/common/proto_convert.h"
#include "server/planner/planner_service.h"

namespace radsearch::planner {

namespace {

const server::RedisScript& CreateScript() {
  static const server::RedisScript* s = new server::RedisScript(R"lua(
redis.call('DEL', KEYS[2])
redis.call('HSET', KEYS[1], 'owner', ARGV[1], 'start', ARGV[2])
redis.call('PEXPIRE', KEYS[1], ARGV[3])
return 1
)lua");
  return *s;
}

// -1: no record; -2 - n: the record holds n measurements, not the expected number; else the
// new count.
const server::RedisScript& AppendScript() {
  static const server::RedisScript* s = new server::RedisScript(R"lua(
if redis.call('EXISTS', KEYS[1]) == 0 then return -1 end
local n = redis.call('LLEN', KEYS[2])
if n ~= tonumber(ARGV[1]) then return -2 - n end
redis.call('RPUSH', KEYS[2], ARGV[2])
redis.call('PEXPIRE', KEYS[1], ARGV[3])
redis.call('PEXPIRE', KEYS[2], ARGV[3])
return n + 1
)lua");
  return *s;
}

const server::RedisScript& LoadScript() {
  static const server::RedisScript* s = new server::RedisScript(R"lua(
local r = redis.call('HMGET', KEYS[1], 'owner', 'start')
if not r[1] or not r[2] then return false end
return {r[1], r[2], redis.call('LRANGE', KEYS[2], 0, -1)}
)lua");
  return *s;
}

const server::RedisScript& CountScript() {
  static const server::RedisScript* s = new server::RedisScript(R"lua(
if redis.call('EXISTS', KEYS[1]) == 0 then return -1 end
return redis.call('LLEN', KEYS[2])
)lua");
  return *s;
}

absl::Status Unreadable(const std::string& id, const std::string& what) {
  return absl::InternalError(
      absl::StrCat("the shared record of session '", id, "' is unreadable: ", what));
}

}  // namespace

SessionStore::SessionStore(server::RedisClient* redis, Options options)
    : redis_(redis),
      options_(std::move(options)),
      ttl_ms_(
          std::to_string(std::max<std::int64_t>(1, std::llround(options_.ttl_seconds * 1000.0)))) {}

std::string SessionStore::Key(const std::string& id) const {
  return absl::StrCat(options_.key_prefix, "session:{", id, "}");
}

absl::Status SessionStore::Create(const std::string& id, const StartParams& params) {
  const std::string key = Key(id);
  absl::StatusOr<server::RedisReply> r =
      redis_->Eval(CreateScript(), {key, key + ":m"},
                   {params.owner, StartParamsToProto(params).SerializeAsString(), ttl_ms_});
  return r.status();
}

absl::StatusOr<std::optional<SessionRecord>> SessionStore::Load(const std::string& id) {
  const std::string key = Key(id);
  absl::StatusOr<server::RedisReply> r = redis_->Eval(LoadScript(), {key, key + ":m"}, {});
  if (!r.ok()) return r.status();
  if (r->nil()) return std::optional<SessionRecord>();
  if (r->elements.size() != 3) return Unreadable(id, "not owner, start and measurements");
  v1::StartSearchRequest start;
  if (!start.ParseFromString(r->elements[1].str)) return Unreadable(id, "the start request");
  absl::StatusOr<StartParams> params = StartParamsFromProto(start);
  if (!params.ok()) return Unreadable(id, std::string(params.status().message()));
  SessionRecord record;
  record.params = *std::move(params);
  record.params.owner = r->elements[0].str;
  for (const server::RedisReply& e : r->elements[2].elements) {
    v1::Measurement m;
    if (!m.ParseFromString(e.str)) return Unreadable(id, "a measurement");
    record.measurements.push_back(server::MeasurementFromProto(m));
  }
  return std::optional<SessionRecord>(std::move(record));
}

absl::StatusOr<SessionStore::Appended> SessionStore::Append(const std::string& id,
                                                            std::int64_t index,
                                                            const Measurement& m) {
  const std::string key = Key(id);
  absl::StatusOr<server::RedisReply> r = redis_->Eval(
      AppendScript(), {key, key + ":m"},
      {std::to_string(index), server::MeasurementToProto(m).SerializeAsString(), ttl_ms_});
  if (!r.ok()) return r.status();
  Appended a;
  if (r->integer == -1) {
    a.gone = true;
  } else if (r->integer < -1) {
    a.count = -2 - r->integer;
  } else {
    a.taken = true;
    a.count = r->integer;
  }
  return a;
}

absl::StatusOr<std::optional<std::int64_t>> SessionStore::Count(const std::string& id) {
  const std::string key = Key(id);
  absl::StatusOr<server::RedisReply> r = redis_->Eval(CountScript(), {key, key + ":m"}, {});
  if (!r.ok()) return r.status();
  if (r->integer < 0) return std::optional<std::int64_t>();
  return std::optional<std::int64_t>(r->integer);
}

absl::Status SessionStore::Delete(const std::string& id) {
  const std::string key = Key(id);
  return redis_->Command({"DEL", key, key + ":m"}).status();
}

}  // namespace radsearch::planner
