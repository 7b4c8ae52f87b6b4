#include "models/nn/denormals.h"

#include <gtest/gtest.h>

#include <limits>

namespace radsearch::nn {
namespace {

// Through a volatile so that the compiler cannot fold the product at compile time.
float Times(float a, float b) {
  volatile float x = a;
  volatile float y = b;
  return x * y;
}

TEST(DenormalsTest, FlushesInsideTheGuardAndRestoresTheCallersMode) {
  const float tiny = std::numeric_limits<float>::min();  // smallest normal
  ASSERT_GT(Times(tiny, 0.5f), 0.0f) << "the default mode keeps subnormal results";
  {
    const ScopedFlushDenormals flush;
#ifdef RADSEARCH_NN_HAVE_MXCSR
    EXPECT_EQ(Times(tiny, 0.5f), 0.0f);  // a subnormal result is flushed (FTZ)
    const float subnormal = std::numeric_limits<float>::denorm_min();
    EXPECT_EQ(Times(subnormal, 1.0f), 0.0f);  // a subnormal input reads as zero (DAZ)
#endif
    EXPECT_EQ(Times(tiny, 2.0f), 2.0f * tiny);  // normal numbers are untouched
  }
  EXPECT_GT(Times(tiny, 0.5f), 0.0f);
}

TEST(DenormalsTest, NestedGuardsRestoreInOrder) {
  const float tiny = std::numeric_limits<float>::min();
  {
    const ScopedFlushDenormals outer;
    { const ScopedFlushDenormals inner; }
#ifdef RADSEARCH_NN_HAVE_MXCSR
    EXPECT_EQ(Times(tiny, 0.5f), 0.0f);  // still inside the outer guard
#endif
  }
  EXPECT_GT(Times(tiny, 0.5f), 0.0f);
}

}  // namespace
}  // namespace radsearch::nn
