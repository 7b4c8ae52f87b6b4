#include "server/planner/session_store.h"

#include <gtest/gtest.h>

#include <thread>

#include "tests/support/redis_server.h"

namespace radsearch::planner {
namespace {

class SessionStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(redis_.ready());
    client_ = redis_.Client();
    ASSERT_NE(client_, nullptr);
  }
  static StartParams Params() {
    StartParams p;
    p.owner = "rover-7";
    p.area = *Area::FromWalls(5, 4, {{2, 0}, {0, 2}});
    p.start = {0, 0};
    p.policy = "bayes";
    p.background_cps = 31.5;
    p.max_steps = 40;
    p.seed = 99;
    p.min_intensity_cps = 100;
    p.max_intensity_cps = 1e6;
    p.background_uncertainty = 0.25;
    return p;
  }
  testing::RedisServer redis_;
  std::unique_ptr<server::RedisClient> client_;
};

TEST_F(SessionStoreTest, ARecordComesBackAsItWasFiledWithItsMeasurementsInOrder) {
  SessionStore store(client_.get(), {});
  ASSERT_TRUE(store.Create("abc", Params()).ok());
  const Measurement m1{{0, 0}, 30.25, 1.0}, m2{{1, 0}, 41.0, 0.5};
  EXPECT_TRUE(store.Append("abc", 0, m1)->taken);
  absl::StatusOr<SessionStore::Appended> second = store.Append("abc", 1, m2);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_TRUE(second->taken);
  EXPECT_EQ(second->count, 2);
  absl::StatusOr<std::optional<SessionRecord>> r = store.Load("abc");
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->has_value());
  const StartParams& p = (*r)->params;
  EXPECT_EQ(p.owner, "rover-7");
  EXPECT_EQ(p.area.Hash(), Params().area.Hash());
  EXPECT_EQ(p.policy, "bayes");
  EXPECT_EQ(p.background_cps, 31.5);
  EXPECT_EQ(p.max_steps, 40);
  EXPECT_EQ(p.seed, 99u);
  EXPECT_EQ(p.max_intensity_cps, 1e6);
  EXPECT_EQ(p.background_uncertainty, 0.25);
  ASSERT_EQ((*r)->measurements.size(), 2u);
  EXPECT_EQ((*r)->measurements[1].position, (Cell{1, 0}));
  EXPECT_EQ((*r)->measurements[1].counts, 41.0);
  EXPECT_EQ((*r)->measurements[1].dwell_seconds, 0.5);
}

TEST_F(SessionStoreTest, AnAppendAtTheWrongCountIsRefusedAndSaysTheCount) {
  SessionStore store(client_.get(), {});
  ASSERT_TRUE(store.Create("abc", Params()).ok());
  const Measurement m{{0, 0}, 30.0, 1.0};
  ASSERT_TRUE(store.Append("abc", 0, m)->taken);
  absl::StatusOr<SessionStore::Appended> stale = store.Append("abc", 0, m);
  ASSERT_TRUE(stale.ok());
  EXPECT_FALSE(stale->taken);
  EXPECT_FALSE(stale->gone);
  EXPECT_EQ(stale->count, 1);
  EXPECT_EQ((*store.Load("abc"))->measurements.size(), 1u);
}

TEST_F(SessionStoreTest, OfRacingAppendsAtOneCountExactlyOneIsTaken) {
  SessionStore store(client_.get(), {});
  ASSERT_TRUE(store.Create("abc", Params()).ok());
  std::atomic<int> taken{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      if (store.Append("abc", 0, {{0, 0}, 30.0, 1.0})->taken) ++taken;
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(taken.load(), 1);
}

TEST_F(SessionStoreTest, CountsTheMeasurementsOfARecord) {
  SessionStore store(client_.get(), {});
  EXPECT_FALSE(store.Count("abc")->has_value());
  ASSERT_TRUE(store.Create("abc", Params()).ok());
  EXPECT_EQ(store.Count("abc")->value_or(-1), 0);
  ASSERT_TRUE(store.Append("abc", 0, {{0, 0}, 30.0, 1.0})->taken);
  EXPECT_EQ(store.Count("abc")->value_or(-1), 1);
}

TEST_F(SessionStoreTest, DeletedAndExpiredRecordsAreGone) {
  SessionStore::Options o;
  o.ttl_seconds = 0.2;
  SessionStore store(client_.get(), o);
  ASSERT_TRUE(store.Create("a", Params()).ok());
  ASSERT_TRUE(store.Delete("a").ok());
  EXPECT_FALSE(store.Load("a")->has_value());
  EXPECT_TRUE(store.Append("a", 0, {{0, 0}, 30.0, 1.0})->gone);
  ASSERT_TRUE(store.Create("b", Params()).ok());
  ASSERT_TRUE(store.Append("b", 0, {{0, 0}, 30.0, 1.0})->taken);
  EXPECT_TRUE(radsearch::testing::WaitFor([&] { return !store.Load("b")->has_value(); }, 5.0));
  EXPECT_FALSE(client_->Command({"EXISTS", "radsearch:session:{b}:m"})->integer);
}

TEST_F(SessionStoreTest, KeysCarryThePrefixAndTheSessionsHashTag) {
  SessionStore::Options o;
  o.key_prefix = "fleet2:";
  SessionStore store(client_.get(), o);
  ASSERT_TRUE(store.Create("xyz", Params()).ok());
  ASSERT_TRUE(store.Append("xyz", 0, {{0, 0}, 30.0, 1.0})->taken);
  EXPECT_EQ(client_->Command({"EXISTS", "fleet2:session:{xyz}", "fleet2:session:{xyz}:m"})->integer,
            2);
  EXPECT_FALSE(SessionStore(client_.get(), {}).Load("xyz")->has_value());
}

TEST_F(SessionStoreTest, AnUnreadableRecordIsInternal) {
  SessionStore store(client_.get(), {});
  ASSERT_TRUE(
      client_->Command({"HSET", "radsearch:session:{bad}", "owner", "o", "start", "\xff\xff"})
          .ok());
  absl::Status s = store.Load("bad").status();
  EXPECT_TRUE(absl::IsInternal(s)) << s;
}

}  // namespace
}  // namespace radsearch::planner
