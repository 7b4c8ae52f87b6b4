#include "models/nn/dense.h"

#include <gtest/gtest.h>

#include "tests/models/nn/gradient_check.h"

namespace radsearch::nn {
namespace {

TEST(DenseTest, ComputesAffineMap) {
  const Dense d({1, 1, 2}, 2);
  // W = [[1, 2], [3, 4]] column-major, b = [10, 20].
  const std::vector<float> params = {1, 3, 2, 4, 10, 20};
  const std::vector<float> x = {1, 1};
  std::vector<float> y(2);
  LayerScratch s;
  d.Forward(params.data(), x.data(), y.data(), 1, &s);
  EXPECT_FLOAT_EQ(y[0], 13.0f);
  EXPECT_FLOAT_EQ(y[1], 27.0f);
  EXPECT_EQ(d.l2_count(), 4);
}

TEST(DenseTest, GradientsMatchFiniteDifferences) { CheckLayerGradients(Dense({2, 3, 4}, 5), 3, 4); }

}  // namespace
}  // namespace radsearch::nn
