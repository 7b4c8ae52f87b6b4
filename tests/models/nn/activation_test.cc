#include "models/nn/activation.h"

#include <gtest/gtest.h>

#include "tests/models/nn/gradient_check.h"

namespace radsearch::nn {
namespace {

TEST(ActivationTest, Values) {
  const std::vector<float> x = {-2.0f, 0.0f, 3.0f};
  std::vector<float> y(3);
  LayerScratch s;
  ActivationLayer({1, 1, 3}, Activation::kRelu).Forward(nullptr, x.data(), y.data(), 1, &s);
  EXPECT_EQ(y, (std::vector<float>{0.0f, 0.0f, 3.0f}));
  ActivationLayer({1, 1, 3}, Activation::kSigmoid).Forward(nullptr, x.data(), y.data(), 1, &s);
  EXPECT_NEAR(y[0], 1.0 / (1.0 + std::exp(2.0)), 1e-6);
  EXPECT_FLOAT_EQ(y[1], 0.5f);
}

TEST(ActivationTest, GradientsMatchFiniteDifferences) {
  CheckLayerGradients(ActivationLayer({2, 2, 3}, Activation::kSigmoid), 2, 5, 1e-3f);
  CheckLayerGradients(ActivationLayer({2, 2, 3}, Activation::kLinear), 2, 6, 1e-3f);
  // Random inputs in [-1, 1) stay more than h = 0.01 from the kink almost surely; the
  // seed is fixed, so this is checked once and for all.
  CheckLayerGradients(ActivationLayer({2, 2, 3}, Activation::kRelu), 2, 6, 1e-3f);
}

}  // namespace
}  // namespace radsearch::nn
