// Finite-difference checks of a layer's Backward against its Forward.
#ifndef RADSEARCH_TESTS_MODELS_NN_GRADIENT_CHECK_H_
#define RADSEARCH_TESTS_MODELS_NN_GRADIENT_CHECK_H_

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "models/nn/layer.h"

namespace radsearch::nn {

// L = sum(y .* r) for fixed random r, so dL/dy = r. Compares dL/dx and dL/dparams from
// Backward with central differences of step h, to a relative tolerance. Inputs closer
// than h to a kink (ReLU at 0, a max-pool tie) would fail: the seeds are fixed.
inline void CheckLayerGradients(const Layer& layer, int batch, unsigned seed,
                                float tolerance = 2e-2f, float h = 1e-2f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const int nx = layer.input_shape().size() * batch;
  const int ny = layer.output_shape().size() * batch;
  std::vector<float> x(nx), params(layer.param_count()), r(ny);
  for (float& v : x) v = u(rng);
  for (float& v : params) v = 0.5f * u(rng);
  for (float& v : r) v = u(rng);

  auto loss = [&](const std::vector<float>& xs, const std::vector<float>& ps) {
    std::vector<float> y(ny);
    LayerScratch s;
    layer.Forward(ps.data(), xs.data(), y.data(), batch, &s);
    double l = 0.0;
    for (int i = 0; i < ny; ++i) l += double(y[i]) * r[i];
    return l;
  };
  std::vector<float> y(ny), dx(nx), dp(params.size(), 0.0f);
  LayerScratch s;
  layer.Forward(params.data(), x.data(), y.data(), batch, &s);
  layer.Backward(params.data(), x.data(), y.data(), r.data(), dx.data(), dp.data(), batch, &s);

  auto compare = [&](std::vector<float>& v, const std::vector<float>& analytic, const char* what) {
    for (size_t i = 0; i < v.size(); ++i) {
      const float keep = v[i];
      v[i] = keep + h;
      const double up = (what[0] == 'x') ? loss(v, params) : loss(x, v);
      v[i] = keep - h;
      const double down = (what[0] == 'x') ? loss(v, params) : loss(x, v);
      v[i] = keep;
      const double numeric = (up - down) / (2.0 * h);
      const double scale = std::max(1.0, std::abs(numeric));
      ASSERT_NEAR(analytic[i], numeric, tolerance * scale) << what << "[" << i << "]";
    }
  };
  compare(x, dx, "x");
  compare(params, dp, "params");
}

}  // namespace radsearch::nn

#endif  // RADSEARCH_TESTS_MODELS_NN_GRADIENT_CHECK_H_
