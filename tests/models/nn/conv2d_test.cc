#include "models/nn/conv2d.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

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

// The textbook definition, for comparison with the optimised kernels.
std::vector<float> ReferenceConvolution(const Conv2d& conv, const std::vector<float>& params,
                                        const std::vector<float>& x, int batch) {
  const Shape in = conv.input_shape();
  const int filters = conv.output_shape().channels;
  const int patch = 9 * in.channels;
  std::vector<float> y(static_cast<size_t>(conv.output_shape().size()) * batch);
  for (int s = 0; s < batch; ++s) {
    for (int py = 0; py < in.height; ++py) {
      for (int px = 0; px < in.width; ++px) {
        for (int o = 0; o < filters; ++o) {
          double sum = params[filters * patch + o];
          for (int ky = 0; ky < 3; ++ky) {
            for (int kx = 0; kx < 3; ++kx) {
              const int iy = py + ky - 1;
              const int ix = px + kx - 1;
              if (iy < 0 || iy >= in.height || ix < 0 || ix >= in.width) continue;
              for (int c = 0; c < in.channels; ++c) {
                const float w = params[((ky * 3 + kx) * in.channels + c) * filters + o];
                sum += double(w) * x[((s * in.height + iy) * in.width + ix) * in.channels + c];
              }
            }
          }
          y[((s * in.height + py) * in.width + px) * filters + o] = static_cast<float>(sum);
        }
      }
    }
  }
  return y;
}

TEST(Conv2dTest, EveryKernelMatchesTheDefinition) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const struct {
    Shape in;
    int filters;
    float zero_fraction;
  } cases[] = {
      {{12, 12, 3}, 8, 0.0f},  {{12, 12, 3}, 8, 0.8f}, {{12, 12, 3}, 16, 0.0f},
      {{12, 12, 3}, 16, 0.9f}, {{6, 6, 8}, 16, 0.0f},  {{6, 6, 16}, 8, 0.0f},
      {{4, 5, 3}, 2, 0.5f},    {{12, 12, 3}, 8, 1.0f},
  };
  LayerScratch scratch;  // Shared by all cases: buffers kept between calls must not leak.
  for (const auto& c : cases) {
    const Conv2d conv(c.in, c.filters);
    const int batch = 3;
    std::vector<float> params(conv.param_count()), x(static_cast<size_t>(c.in.size()) * batch);
    for (float& v : params) v = u(rng);
    for (float& v : x) v = (u(rng) + 1.0f) * 0.5f < c.zero_fraction ? 0.0f : u(rng);
    std::vector<float> y(static_cast<size_t>(conv.output_shape().size()) * batch);
    conv.Forward(params.data(), x.data(), y.data(), batch, &scratch);
    conv.Forward(params.data(), x.data(), y.data(), batch, &scratch);
    const std::vector<float> want = ReferenceConvolution(conv, params, x, batch);
    for (size_t i = 0; i < y.size(); ++i) {
      ASSERT_NEAR(y[i], want[i], 1e-4f)
          << c.in.height << "x" << c.in.width << "x" << c.in.channels << " -> " << c.filters
          << ", zeros " << c.zero_fraction << ", output " << i;
    }
  }
}

TEST(Conv2dTest, ForwardFromPlanesMatchesForwardOnChannelsLast) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const Conv2d conv({12, 12, 4}, 8);
  const int batch = 2;
  const int hw = 144;
  std::vector<float> params(conv.param_count()), planes(4 * hw * batch), nhwc(planes.size());
  for (float& v : params) v = u(rng);
  for (float& v : planes) v = u(rng);
  for (int s = 0; s < batch; ++s) {
    for (int c = 0; c < 4; ++c) {
      for (int p = 0; p < hw; ++p) nhwc[(s * hw + p) * 4 + c] = planes[(s * 4 + c) * hw + p];
    }
  }
  std::vector<float> a(8 * hw * batch), b(a.size());
  LayerScratch s1, s2;
  conv.Forward(params.data(), nhwc.data(), a.data(), batch, &s1);
  ASSERT_TRUE(conv.ForwardFromPlanes(params.data(), planes.data(), b.data(), batch, &s2));
  EXPECT_EQ(a, b);
  // Shapes without the planar kernel say so and leave the work to Forward.
  const Conv2d wide({6, 6, 8}, 16);
  std::vector<float> p2(wide.param_count()), x2(288), y2(576);
  EXPECT_FALSE(wide.ForwardFromPlanes(p2.data(), x2.data(), y2.data(), 1, &s1));
}

}  // namespace
}  // namespace radsearch::nn
