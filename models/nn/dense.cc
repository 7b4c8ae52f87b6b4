#include "models/nn/dense.h"

#include <algorithm>
#include <cmath>

namespace radsearch::nn {

void Dense::Init(float* params, const std::function<float()>& uniform) const {
  const float limit = std::sqrt(6.0f / static_cast<float>(in_.size() + units_));
  for (int i = 0; i < l2_count(); ++i) params[i] = limit * uniform();
  std::fill(params + l2_count(), params + param_count(), 0.0f);
}

void Dense::Forward(const float* params, const float* x, float* y, int batch, LayerScratch*) const {
  const int in = in_.size();
  MatrixMap out(y, units_, batch);
  out.noalias() = ConstMatrixMap(params, units_, in) * ConstMatrixMap(x, in, batch);
  out.colwise() += Eigen::Map<const Eigen::VectorXf>(params + units_ * in, units_);
}

void Dense::Backward(const float* params, const float* x, const float*, const float* dy, float* dx,
                     float* dparams, int batch, LayerScratch*) const {
  const int in = in_.size();
  const ConstMatrixMap grad_out(dy, units_, batch);
  MatrixMap(dparams, units_, in).noalias() += grad_out * ConstMatrixMap(x, in, batch).transpose();
  Eigen::Map<Eigen::VectorXf>(dparams + units_ * in, units_) += grad_out.rowwise().sum();
  if (dx != nullptr) {
    MatrixMap(dx, in, batch).noalias() = ConstMatrixMap(params, units_, in).transpose() * grad_out;
  }
}

}  // namespace radsearch::nn
