// The records of live searches in Redis, shared by planner replicas: each search's start
// request (with its pinned model version and resolved defaults), the identity that started it,
// and its measurements in order. Any replica rebuilds a search it does not hold by replaying
// them (SessionManager).
//
// Layout, for a session id ID under the key prefix P ("radsearch:" by default):
//   P session:{ID}    hash: owner, start (a radsearch.v1.StartSearchRequest)
//   P session:{ID}:m  list: the measurements (radsearch.v1.Measurement), first to last
// Both keys share the hash tag {ID}, so a Redis Cluster keeps them on one shard, and expire
// after the idle timeout from the last measurement taken.
#ifndef RADSEARCH_SERVER_PLANNER_SESSION_STORE_H_
#define RADSEARCH_SERVER_PLANNER_SESSION_STORE_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/common/redis_client.h"
#include "server/planner/session_manager.h"

namespace radsearch::planner {

// A search as the store keeps it.
struct SessionRecord {
  StartParams params;  // owner included; policy, model, version and defaults resolved.
  std::vector<Measurement> measurements;
};

class SessionStore {
 public:
  struct Options {
    std::string key_prefix = "radsearch:";
    double ttl_seconds = 600.0;  // Records untouched this long expire (the idle timeout).
  };
  // `redis` must outlive the store.
  SessionStore(server::RedisClient* redis, Options options);

  // Files a new search with no measurement yet. UNAVAILABLE / INTERNAL from Redis.
  absl::Status Create(const std::string& id, const StartParams& params);
  // The search's record, or nullopt when there is none (never filed, ended, or expired).
  // INTERNAL for a record this planner cannot read.
  absl::StatusOr<std::optional<SessionRecord>> Load(const std::string& id);

  // What Append found.
  struct Appended {
    bool taken = false;      // The measurement is now number `index` + 1.
    bool gone = false;       // No record: the search ended or expired.
    std::int64_t count = 0;  // When not taken and not gone: how many the record holds.
  };
  // Appends `m` if the record holds exactly `index` measurements (so that two replicas that
  // hold stale copies of one search cannot both append), and renews the record's expiry.
  absl::StatusOr<Appended> Append(const std::string& id, std::int64_t index, const Measurement& m);
  // How many measurements the record holds; nullopt when there is none.
  absl::StatusOr<std::optional<std::int64_t>> Count(const std::string& id);
  // Removes the record (nothing happens when there is none).
  absl::Status Delete(const std::string& id);

  // Thread-safe.

 private:
  std::string Key(const std::string& id) const;
  server::RedisClient* redis_;
  Options options_;
  std::string ttl_ms_;
};

}  // namespace radsearch::planner

#endif  // RADSEARCH_SERVER_PLANNER_SESSION_STORE_H_
