// A real redis-server (Debian's) for one test, on a free port of 127.0.0.1, keeping nothing
// on disk; stopped when the object goes.
#ifndef RADSEARCH_TESTS_SUPPORT_REDIS_SERVER_H_
#define RADSEARCH_TESTS_SUPPORT_REDIS_SERVER_H_

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "server/common/redis_client.h"
#include "tests/support/child_process.h"

namespace radsearch::testing {

class RedisServer {
 public:
  // Starts redis-server (with `extra` arguments: {"--requirepass", "secret"}) on a free port
  // and waits until it listens; fails the test if it cannot.
  explicit RedisServer(const std::vector<std::string>& extra = {}) {
    port_ = StartOnFreePort(&process_, [&extra](int port) {
      std::vector<std::string> argv = {
          "redis-server", "--port", std::to_string(port), "--bind", "127.0.0.1",
          "--save",       "",       "--appendonly",       "no"};
      argv.insert(argv.end(), extra.begin(), extra.end());
      return argv;
    });
    ready_ = port_ != 0;
    EXPECT_TRUE(ready_) << "redis-server did not start (is the Debian package installed?)";
  }

  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  bool ready() const { return ready_; }
  // A client of this server.
  std::unique_ptr<server::RedisClient> Client() const {
    server::RedisClient::Options o;
    o.address = address();
    auto c = server::RedisClient::Connect(o);
    EXPECT_TRUE(c.ok()) << c.status();
    return c.ok() ? *std::move(c) : nullptr;
  }
  // Stops the server at once (SIGKILL), as a crash would.
  void Kill() { process_.Kill(SIGKILL); }

 private:
  ChildProcess process_;
  int port_ = 0;
  bool ready_ = false;
};

}  // namespace radsearch::testing

#endif  // RADSEARCH_TESTS_SUPPORT_REDIS_SERVER_H_
