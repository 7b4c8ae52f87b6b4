#include "models/nn/adam.h"

#include <cmath>

namespace radsearch::nn {

void Adam::Step(float* params, const float* grads) {
  ++t_;
  const double b1t = 1.0 - std::pow(double(options_.beta1), double(t_));
  const double b2t = 1.0 - std::pow(double(options_.beta2), double(t_));
  const float lr_t = static_cast<float>(options_.learning_rate * std::sqrt(b2t) / b1t);
  const float b1 = options_.beta1;
  const float b2 = options_.beta2;
  const float eps = options_.epsilon;
  const size_t n = m_.size();
  for (size_t i = 0; i < n; ++i) {
    const float g = grads[i];
    m_[i] = b1 * m_[i] + (1.0f - b1) * g;
    v_[i] = b2 * v_[i] + (1.0f - b2) * g * g;
    params[i] -= lr_t * m_[i] / (std::sqrt(v_[i]) + eps);
  }
}

}  // namespace radsearch::nn
