#include "models/nn/activation.h"

namespace radsearch::nn {
namespace {

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

}  // namespace

void Relu::Forward(const float*, const float* x, float* y, int batch, LayerScratch*) const {
  const int n = shape_.size() * batch;
  ArrayMap(y, n) = ConstArrayMap(x, n).max(0.0f);
}

void Relu::Backward(const float*, const float*, const float* y, const float* dy, float* dx, float*,
                    int batch, LayerScratch*) const {
  if (dx == nullptr) return;
  const int n = shape_.size() * batch;
  ArrayMap(dx, n) = (ConstArrayMap(y, n) > 0.0f).select(ConstArrayMap(dy, n), 0.0f);
}

void Sigmoid::Forward(const float*, const float* x, float* y, int batch, LayerScratch*) const {
  const int n = shape_.size() * batch;
  ArrayMap(y, n) = 1.0f / (1.0f + (-ConstArrayMap(x, n)).exp());
}

void Sigmoid::Backward(const float*, const float*, const float* y, const float* dy, float* dx,
                       float*, int batch, LayerScratch*) const {
  if (dx == nullptr) return;
  const int n = shape_.size() * batch;
  const ConstArrayMap out(y, n);
  ArrayMap(dx, n) = ConstArrayMap(dy, n) * out * (1.0f - out);
}

}  // namespace radsearch::nn
