#include "models/nn/conv2d.h"

#include <gtest/gtest.h>

#include "tests/models/nn/gradient_check.h"

namespace radsearch::nn {
namespace {

TEST(Conv2dTest, SamePaddingOnAKnownKernel) {
  // One channel in, one filter: the kernel sums the 3 x 3 neighbourhood, bias 1.
  const Conv2d conv({3, 3, 1}, 1);
  std::vector<float> params(conv.param_count(), 1.0f);
  const std::vector<float> x = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  std::vector<float> y(9);
  LayerScratch s;
  conv.Forward(params.data(), x.data(), y.data(), 1, &s);
  EXPECT_FLOAT_EQ(y[4], 45.0f + 1.0f);                  // Centre sees all nine.
  EXPECT_FLOAT_EQ(y[0], 1 + 2 + 4 + 5 + 1.0f);          // Corner sees four.
  EXPECT_FLOAT_EQ(y[1], 1 + 2 + 3 + 4 + 5 + 6 + 1.0f);  // Edge sees six.
}

TEST(Conv2dTest, GradientsMatchFiniteDifferences) {
  CheckLayerGradients(Conv2d({4, 5, 3}, 2), 2, 1);
  CheckLayerGradients(Conv2d({6, 6, 8}, 4), 1, 2);
  // The shapes with dedicated kernels: the planar first layer (3 -> 8 and 3 -> 16 on
  // 12 x 12) and the channel-vectorised second (8 -> 16 on 6 x 6).
  CheckLayerGradients(Conv2d({12, 12, 3}, 8), 2, 7);
  CheckLayerGradients(Conv2d({5, 7, 2}, 16), 2, 8);
  CheckLayerGradients(Conv2d({6, 6, 8}, 16), 2, 9);
}

}  // namespace
}  // namespace radsearch::nn
