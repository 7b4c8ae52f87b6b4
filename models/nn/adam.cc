#include "models/nn/adam.h"

#include <Eigen/Core>
#include <cmath>

#include "models/nn/denormals.h"

namespace radsearch::nn {

void Adam::Step(float* params, const float* grads) {
  const ScopedFlushDenormals flush;
  ++t_;
  const double b1t = 1.0 - std::pow(double(options_.beta1), double(t_));
  const double b2t = 1.0 - std::pow(double(options_.beta2), double(t_));
  const float lr_t = static_cast<float>(options_.learning_rate * std::sqrt(b2t) / b1t);
  const float b1 = options_.beta1;
  const float b2 = options_.beta2;
  const Eigen::Index n = static_cast<Eigen::Index>(m_.size());
  const Eigen::Map<const Eigen::ArrayXf> g(grads, n);
  Eigen::Map<Eigen::ArrayXf> m(m_.data(), n);
  Eigen::Map<Eigen::ArrayXf> v(v_.data(), n);
  m = b1 * m + (1.0f - b1) * g;
  v = b2 * v + (1.0f - b2) * g.square();
  Eigen::Map<Eigen::ArrayXf>(params, n) -= lr_t * m / (v.sqrt() + options_.epsilon);
}

}  // namespace radsearch::nn
