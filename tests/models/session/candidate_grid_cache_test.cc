#include "models/session/candidate_grid_cache.h"

#include <gtest/gtest.h>

namespace radsearch {
namespace {

TEST(CandidateGridCacheTest, OneGridPerArea) {
  CandidateGridCache cache(4);
  const Area a = Area::Empty(5, 5);
  const Area b = *Area::FromLayoutText("...\n.#.\n...\n");
  std::shared_ptr<const CandidateGrid> ga = cache.For(a);
  EXPECT_EQ(cache.For(Area::Empty(5, 5)), ga);
  std::shared_ptr<const CandidateGrid> gb = cache.For(b);
  EXPECT_NE(gb, ga);
  EXPECT_EQ(gb->area().Hash(), b.Hash());
  EXPECT_EQ(cache.size(), 2);
}

TEST(CandidateGridCacheTest, EvictsTheLeastRecentlyUsedAndKeepsAHeldGridAlive) {
  CandidateGridCache cache(2);
  std::shared_ptr<const CandidateGrid> first = cache.For(Area::Empty(2, 2));
  cache.For(Area::Empty(3, 3));
  cache.For(Area::Empty(2, 2));  // Now the 3 x 3 is the oldest.
  cache.For(Area::Empty(4, 4));
  EXPECT_EQ(cache.size(), 2);
  EXPECT_EQ(cache.For(Area::Empty(2, 2)), first);
  EXPECT_EQ(first->area().width(), 2);  // Still valid for its holder either way.
}

TEST(CandidateGridCacheTest, ACapacityBelowOneKeepsOne) {
  CandidateGridCache cache(0);
  cache.For(Area::Empty(2, 2));
  cache.For(Area::Empty(3, 3));
  EXPECT_EQ(cache.size(), 1);
}

}  // namespace
}  // namespace radsearch
