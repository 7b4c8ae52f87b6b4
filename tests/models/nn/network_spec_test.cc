#include "models/nn/network_spec.h"

#include <gtest/gtest.h>

namespace radsearch::nn {
namespace {

TEST(NetworkSpecTest, DefaultIsTheAuthorsNetwork) {
  const NetworkSpec spec;
  EXPECT_TRUE(spec.Validate().ok());
  EXPECT_EQ(spec.ToString(), "12x12x3 c8r p c16r d16s d8s d4");
  EXPECT_EQ(spec.input_size(), 432);
}

TEST(NetworkSpecTest, RefusesBadSpecs) {
  NetworkSpec s;
  s.num_actions = 0;
  EXPECT_FALSE(s.Validate().ok());
  s = NetworkSpec();
  s.convs[0].filters = 0;
  EXPECT_FALSE(s.Validate().ok());
  s = NetworkSpec();
  s.input_height = 1;
  EXPECT_FALSE(s.Validate().ok());
  s = NetworkSpec();
  s.dense[0].activation = static_cast<Activation>(9);
  EXPECT_FALSE(s.Validate().ok());
}

}  // namespace
}  // namespace radsearch::nn
