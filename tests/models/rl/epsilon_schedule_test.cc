#include "models/rl/epsilon_schedule.h"

#include <gtest/gtest.h>

namespace radsearch::rl {
namespace {

TEST(EpsilonScheduleTest, LinearThenFlat) {
  const EpsilonSchedule e(1.0, 0.1, 1000000);
  EXPECT_DOUBLE_EQ(e(0), 1.0);
  EXPECT_DOUBLE_EQ(e(500000), 0.55);
  EXPECT_DOUBLE_EQ(e(1000000), 0.1);
  EXPECT_DOUBLE_EQ(e(5000000), 0.1);
  EXPECT_DOUBLE_EQ(EpsilonSchedule(1.0, 0.2, 0)(0), 0.2);
}

}  // namespace
}  // namespace radsearch::rl
