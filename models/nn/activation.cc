#include "models/nn/activation.h"

namespace radsearch::nn {
namespace {

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

}  // namespace

void ActivationLayer::Forward(const float*, const float* x, float* y, int batch,
                              LayerScratch*) const {
  const int n = shape_.size() * batch;
  const ConstArrayMap in(x, n);
  switch (kind_) {
    case Activation::kRelu:
      ArrayMap(y, n) = in.max(0.0f);
      break;
    case Activation::kSigmoid:
      ArrayMap(y, n) = 1.0f / (1.0f + (-in).exp());
      break;
    case Activation::kLinear:
      ArrayMap(y, n) = in;
      break;
  }
}

void ActivationLayer::Backward(const float*, const float*, const float* y, const float* dy,
                               float* dx, float*, int batch, LayerScratch*) const {
  if (dx == nullptr) return;
  const int n = shape_.size() * batch;
  const ConstArrayMap out(y, n);
  const ConstArrayMap grad(dy, n);
  switch (kind_) {
    case Activation::kRelu:
      ArrayMap(dx, n) = (out > 0.0f).select(grad, 0.0f);
      break;
    case Activation::kSigmoid:
      ArrayMap(dx, n) = grad * out * (1.0f - out);
      break;
    case Activation::kLinear:
      ArrayMap(dx, n) = grad;
      break;
  }
}

}  // namespace radsearch::nn
