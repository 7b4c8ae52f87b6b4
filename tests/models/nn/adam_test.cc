#include "models/nn/adam.h"

#include <gtest/gtest.h>

#include <cmath>

namespace radsearch::nn {
namespace {

TEST(AdamTest, FirstStepMovesByTheLearningRate) {
  Adam adam(2, {});
  std::vector<float> p = {1.0f, -1.0f};
  const std::vector<float> g = {0.5f, -3.0f};
  adam.Step(p.data(), g.data());
  // With bias correction the first step is lr * g / |g|.
  EXPECT_NEAR(p[0], 1.0f - 1e-3f, 1e-6);
  EXPECT_NEAR(p[1], -1.0f + 1e-3f, 1e-6);
  EXPECT_EQ(adam.steps(), 1);
}

TEST(AdamTest, MinimisesAQuadratic) {
  Adam::Options o;
  o.learning_rate = 0.05f;
  Adam adam(1, o);
  std::vector<float> p = {5.0f};
  for (int i = 0; i < 2000; ++i) {
    const std::vector<float> g = {2.0f * (p[0] - 2.0f)};
    adam.Step(p.data(), g.data());
  }
  EXPECT_NEAR(p[0], 2.0f, 1e-2);
}

}  // namespace
}  // namespace radsearch::nn
