#include "common/lru_cache.h"

#include <gtest/gtest.h>

#include <string>

namespace radsearch {
namespace {

TEST(LruCacheTest, MakesAValueOnceAndEvictsTheLeastRecentlyUsed) {
  LruCache<std::string> cache(2);
  int made = 0;
  auto make = [&](const char* v) {
    return [&made, v] {
      ++made;
      return std::string(v);
    };
  };
  EXPECT_EQ(cache.Get(1, make("one")), "one");
  EXPECT_EQ(cache.Get(2, make("two")), "two");
  EXPECT_EQ(cache.Get(1, make("again")), "one");  // Cached: 1 is now the most recent.
  EXPECT_EQ(made, 2);
  EXPECT_EQ(cache.Get(3, make("three")), "three");  // Evicts 2, the least recent.
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_TRUE(cache.Contains(1));
  EXPECT_FALSE(cache.Contains(2));
  EXPECT_EQ(cache.Get(2, make("two again")), "two again");
  EXPECT_EQ(made, 4);
  EXPECT_FALSE(cache.Contains(1));
}

TEST(LruCacheTest, ResetEmptiesAndResizes) {
  LruCache<int> cache(0);  // Holds at least one.
  EXPECT_EQ(cache.capacity(), 1u);
  cache.Get(1, [] { return 10; });
  cache.Reset(3);
  EXPECT_EQ(cache.size(), 0u);
  EXPECT_EQ(cache.capacity(), 3u);
  for (int k = 0; k < 5; ++k) cache.Get(k, [k] { return k; });
  EXPECT_EQ(cache.size(), 3u);
  EXPECT_TRUE(cache.Contains(4));
  EXPECT_FALSE(cache.Contains(1));
}

TEST(LruCacheTest, ACopyKeepsItsOwnOrder) {
  LruCache<int> cache(2);
  cache.Get(1, [] { return 1; });
  cache.Get(2, [] { return 2; });
  LruCache<int> copy = cache;
  copy.Get(1, [] { return -1; });  // 1 is now the copy's most recent...
  copy.Get(3, [] { return 3; });   // ...so 2 goes,
  EXPECT_TRUE(copy.Contains(1));
  EXPECT_FALSE(copy.Contains(2));
  EXPECT_TRUE(cache.Contains(1));  // and the original is untouched.
  EXPECT_TRUE(cache.Contains(2));
  EXPECT_FALSE(cache.Contains(3));
}

}  // namespace
}  // namespace radsearch
