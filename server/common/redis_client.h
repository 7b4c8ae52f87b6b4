// A small synchronous Redis client (hiredis) for the state that planner replicas and trainer
// workers share: a pool of connections, each command on one of them, scripts by digest.
#ifndef RADSEARCH_SERVER_COMMON_REDIS_CLIENT_H_
#define RADSEARCH_SERVER_COMMON_REDIS_CLIENT_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

struct redisContext;

namespace radsearch::server {

// One reply, as Redis sent it. Error replies never reach here: they are statuses.
struct RedisReply {
  enum class Type { kNil, kInteger, kString, kArray };
  Type type = Type::kNil;
  std::int64_t integer = 0;          // kInteger.
  std::string str;                   // kString (bulk and status replies).
  std::vector<RedisReply> elements;  // kArray.
  bool nil() const { return type == Type::kNil; }
};

// A Lua script with its SHA-1 digest, sent by digest (EVALSHA) and in full only when the
// server does not know it yet (after a restart, say).
class RedisScript {
 public:
  explicit RedisScript(std::string source);
  const std::string& source() const { return source_; }
  const std::string& sha1() const { return sha1_; }

 private:
  std::string source_;
  std::string sha1_;
};

class RedisClient {
 public:
  struct Options {
    // "host:port" or "redis://host:port[/db]"; the host may be a name or an IPv4 / [IPv6]
    // address.
    std::string address = "127.0.0.1:6379";
    // Each connect, read and write gives up after this long: a command on a Redis that
    // stopped answering fails (UNAVAILABLE) instead of hanging the caller.
    double timeout_seconds = 2.0;
    // Connections kept open between commands; more are opened under load and closed after.
    int max_idle_connections = 16;
    // Sent with AUTH on every connection when not empty (Redis' requirepass, or an ACL user's
    // password with `username`).
    std::string username;
    std::string password;
  };

  // Connects once and sends PING, so that a wrong address fails here. UNAVAILABLE when Redis
  // cannot be reached, INVALID_ARGUMENT for an address that is not one, PERMISSION_DENIED
  // when Redis wants a password that was not given or refuses the one given.
  static absl::StatusOr<std::unique_ptr<RedisClient>> Connect(const Options& options);
  ~RedisClient();

  // Sends one command (its words, binary-safe) and returns the reply. UNAVAILABLE when the
  // connection fails or times out (the connection is dropped; the next command opens a new
  // one), INTERNAL for an error reply, naming the command and what Redis said.
  absl::StatusOr<RedisReply> Command(const std::vector<std::string>& args);
  // EVALSHA of `script` with its keys and arguments, EVAL where Redis answers NOSCRIPT.
  absl::StatusOr<RedisReply> Eval(const RedisScript& script, const std::vector<std::string>& keys,
                                  const std::vector<std::string>& args);

  // How many commands were sent, and how many failed (either kind of failure).
  std::int64_t commands() const { return commands_.load(); }
  std::int64_t errors() const { return errors_.load(); }
  // host:port, as the logs name it.
  const std::string& endpoint() const { return endpoint_; }

  // Thread-safe: any number of threads may send commands at once, each on its own connection.

 private:
  struct Deleter {
    void operator()(redisContext* c) const;
  };
  using Connection = std::unique_ptr<redisContext, Deleter>;
  RedisClient() = default;
  absl::StatusOr<Connection> Open();
  absl::StatusOr<RedisReply> Send(const std::vector<std::string>& args);

  Options options_;
  std::string host_;
  int port_ = 0;
  int db_ = 0;
  std::string endpoint_;
  std::mutex mu_;
  std::vector<Connection> idle_;  // Guarded by mu_.
  std::atomic<std::int64_t> commands_{0};
  std::atomic<std::int64_t> errors_{0};
};

}  // namespace radsearch::server

#endif  // RADSEARCH_SERVER_COMMON_REDIS_CLIENT_H_
