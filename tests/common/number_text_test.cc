#include "common/number_text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

namespace radsearch {
namespace {

TEST(NumberTextTest, AValueJustPastALimitDoesNotReadAsTheLimit) {
  EXPECT_EQ(ExactText(3600.0000001), "3600.0000001");
  EXPECT_EQ(ExactText(3600.0), "3600");
  EXPECT_EQ(ExactText(1e-310), "1e-310");
  EXPECT_EQ(ExactText(25.0), "25");
  EXPECT_EQ(ExactText(0.1), "0.1");
}

TEST(NumberTextTest, EveryValueReadsBackExactly) {
  for (double x : {1.0 / 3.0, 123456789.123456789, 5e-324, 1.7976931348623157e308, -2.5}) {
    EXPECT_EQ(std::strtod(ExactText(x).c_str(), nullptr), x) << ExactText(x);
  }
  EXPECT_EQ(ExactText(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(ExactText(std::nan("")), "nan");
}

}  // namespace
}  // namespace radsearch
