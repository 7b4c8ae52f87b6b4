#include "models/nn/max_pool.h"

#include <gtest/gtest.h>

#include "tests/models/nn/gradient_check.h"

namespace radsearch::nn {
namespace {

TEST(MaxPoolTest, TakesTheWindowMaximum) {
  const MaxPool2x2 pool({2, 4, 1});
  const std::vector<float> x = {1, 5, 2, 0, 3, 4, -1, 7};
  std::vector<float> y(2);
  LayerScratch s;
  pool.Forward(nullptr, x.data(), y.data(), 1, &s);
  EXPECT_FLOAT_EQ(y[0], 5.0f);
  EXPECT_FLOAT_EQ(y[1], 7.0f);
  EXPECT_EQ(pool.output_shape().width, 2);
}

TEST(MaxPoolTest, GradientsMatchFiniteDifferences) {
  CheckLayerGradients(MaxPool2x2({4, 6, 3}), 2, 3, 2e-2f, 1e-3f);
}

TEST(MaxPoolTest, GradientGoesToTheFirstMaximumAndNowhereElse) {
  // 3 x 4, one channel: the odd last row is dropped. Window 0 ties (5 at two places),
  // window 1 has its maximum last.
  const MaxPool2x2 pool({3, 4, 1});
  const std::vector<float> x = {5, 1, 2, 0,   //
                                5, 3, 4, 7,   //
                                9, 9, 9, 9};  // dropped
  std::vector<float> y(2);
  LayerScratch s;
  pool.Forward(nullptr, x.data(), y.data(), 1, &s);
  const std::vector<float> dy = {10, 20};
  std::vector<float> dx(12, -1.0f);  // stale values must not survive
  pool.Backward(nullptr, x.data(), y.data(), dy.data(), dx.data(), nullptr, 1, &s);
  const std::vector<float> want = {10, 0, 0, 0,   //
                                   0,  0, 0, 20,  //
                                   0,  0, 0, 0};
  EXPECT_EQ(dx, want);
}

}  // namespace
}  // namespace radsearch::nn
