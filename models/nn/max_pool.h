// 2 x 2 max pooling with stride 2 (odd trailing rows / columns are dropped).
#ifndef RADSEARCH_MODELS_NN_MAX_POOL_H_
#define RADSEARCH_MODELS_NN_MAX_POOL_H_

#include "models/nn/layer.h"

namespace radsearch::nn {

class MaxPool2x2 final : public Layer {
 public:
  explicit MaxPool2x2(Shape in) : in_(in) {}
  Shape input_shape() const override { return in_; }
  Shape output_shape() const override { return {in_.height / 2, in_.width / 2, in_.channels}; }
  void Forward(const float* params, const float* x, float* y, int batch,
               LayerScratch* scratch) const override;
  // The gradient goes to the first maximum of each window (in row order).
  void Backward(const float* params, const float* x, const float* y, const float* dy, float* dx,
                float* dparams, int batch, LayerScratch* scratch) const override;

 private:
  Shape in_;
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_MAX_POOL_H_
