#include "server/common/redis_client.h"

#include <gtest/gtest.h>

#include <fstream>
#include <thread>
#include <vector>

#include "server/common/grpc_server.h"
#include "tests/support/redis_server.h"
#include "tests/support/scratch_dir.h"

namespace radsearch::server {
namespace {

using radsearch::testing::RedisServer;

TEST(RedisClientTest, SendsCommandsAndReadsEveryReplyType) {
  RedisServer redis;
  ASSERT_TRUE(redis.ready());
  std::unique_ptr<RedisClient> c = redis.Client();
  ASSERT_NE(c, nullptr);
  const std::string binary("a\0b\r\n", 5);
  ASSERT_TRUE(c->Command({"SET", "k", binary}).ok());
  absl::StatusOr<RedisReply> got = c->Command({"GET", "k"});
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_EQ(got->type, RedisReply::Type::kString);
  EXPECT_EQ(got->str, binary);
  EXPECT_TRUE(c->Command({"GET", "missing"})->nil());
  ASSERT_TRUE(c->Command({"RPUSH", "l", "x", "y"}).ok());
  absl::StatusOr<RedisReply> list = c->Command({"LRANGE", "l", "0", "-1"});
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->elements.size(), 2u);
  EXPECT_EQ(list->elements[1].str, "y");
  EXPECT_EQ(c->Command({"INCR", "n"})->integer, 1);
}

TEST(RedisClientTest, AnErrorReplyIsInternalAndNamesTheCommand) {
  RedisServer redis;
  ASSERT_TRUE(redis.ready());
  std::unique_ptr<RedisClient> c = redis.Client();
  ASSERT_TRUE(c->Command({"SET", "k", "text"}).ok());
  absl::StatusOr<RedisReply> r = c->Command({"INCR", "k"});
  EXPECT_TRUE(absl::IsInternal(r.status())) << r.status();
  EXPECT_NE(r.status().message().find("INCR"), std::string::npos) << r.status();
  EXPECT_EQ(c->errors(), 1);
}

TEST(RedisClientTest, ScriptsRunByDigestAndAreLoadedWhenRedisForgotThem) {
  RedisServer redis;
  ASSERT_TRUE(redis.ready());
  std::unique_ptr<RedisClient> c = redis.Client();
  const RedisScript script("return redis.call('INCRBY', KEYS[1], ARGV[1])");
  EXPECT_EQ(script.sha1().size(), 40u);
  EXPECT_EQ(c->Eval(script, {"n"}, {"5"})->integer, 5);
  EXPECT_EQ(c->Eval(script, {"n"}, {"2"})->integer, 7);
  ASSERT_TRUE(c->Command({"SCRIPT", "FLUSH"}).ok());
  EXPECT_EQ(c->Eval(script, {"n"}, {"1"})->integer, 8);
  EXPECT_EQ(c->errors(), 0);
}

TEST(RedisClientTest, ABadAddressIsInvalidAndNoServerIsUnavailable) {
  for (const std::string bad : {"localhost", ":6379", "host:0", "host:99999", "redis://h:1/x"}) {
    RedisClient::Options o;
    o.address = bad;
    EXPECT_TRUE(absl::IsInvalidArgument(RedisClient::Connect(o).status())) << bad;
  }
  RedisClient::Options o;
  o.address = "redis://127.0.0.1:" + std::to_string(radsearch::testing::FreeLoopbackPort());
  absl::StatusOr<std::unique_ptr<RedisClient>> c = RedisClient::Connect(o);
  EXPECT_TRUE(absl::IsUnavailable(c.status())) << c.status();
}

TEST(RedisClientTest, ADeadServerFailsEveryCommandWithUnavailable) {
  RedisServer redis;
  ASSERT_TRUE(redis.ready());
  std::unique_ptr<RedisClient> c = redis.Client();
  ASSERT_TRUE(c->Command({"PING"}).ok());
  redis.Kill();
  EXPECT_TRUE(absl::IsUnavailable(c->Command({"PING"}).status()));
  EXPECT_TRUE(absl::IsUnavailable(c->Command({"PING"}).status()));
  EXPECT_EQ(c->errors(), 2);
}

TEST(RedisClientTest, AuthenticatesWhereRedisWantsAPassword) {
  RedisServer redis(std::vector<std::string>{"--requirepass", "s3cret"});
  ASSERT_TRUE(redis.ready());
  RedisClient::Options o;
  o.address = redis.address();
  absl::Status none = RedisClient::Connect(o).status();
  EXPECT_TRUE(absl::IsPermissionDenied(none)) << none;
  EXPECT_NE(none.message().find("wants a password"), std::string::npos) << none;
  o.password = "wrong";
  EXPECT_TRUE(absl::IsPermissionDenied(RedisClient::Connect(o).status()));
  o.password = "s3cret";
  absl::StatusOr<std::unique_ptr<RedisClient>> c = RedisClient::Connect(o);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_TRUE((*c)->Command({"SET", "k", "v"}).ok());
}

TEST(RedisClientTest, ThePasswordComesFromItsFile) {
  radsearch::testing::ScratchDir dir;
  RedisFlags flags;
  flags.address = "127.0.0.1:6379";
  EXPECT_TRUE(RedisClientOptions(flags)->password.empty());
  flags.password_file = dir.str() + "/password";
  std::ofstream(flags.password_file) << "s3cret\n";
  EXPECT_EQ(RedisClientOptions(flags)->password, "s3cret");
  std::ofstream(flags.password_file) << "";
  EXPECT_TRUE(absl::IsInvalidArgument(RedisClientOptions(flags).status()));
}

TEST(RedisClientTest, ManyThreadsShareOneClient) {
  RedisServer redis;
  ASSERT_TRUE(redis.ready());
  std::unique_ptr<RedisClient> c = redis.Client();
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&c] {
      for (int i = 0; i < 200; ++i) ASSERT_TRUE(c->Command({"INCR", "n"}).ok());
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(c->Command({"GET", "n"})->str, "1600");
}

}  // namespace
}  // namespace radsearch::server
