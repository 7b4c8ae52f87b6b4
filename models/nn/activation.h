// Element-wise activations.
#ifndef RADSEARCH_MODELS_NN_ACTIVATION_H_
#define RADSEARCH_MODELS_NN_ACTIVATION_H_

#include "models/nn/layer.h"
#include "models/nn/network_spec.h"

namespace radsearch::nn {

// ReLU (Backward uses y: the gradient passes where the output is positive) or sigmoid
// (dy * y * (1 - y)); kLinear passes values and gradients through.
class ActivationLayer final : public Layer {
 public:
  ActivationLayer(Shape shape, Activation kind) : shape_(shape), kind_(kind) {}
  Shape input_shape() const override { return shape_; }
  Shape output_shape() const override { return shape_; }
  Activation kind() const { return kind_; }
  void Forward(const float* params, const float* x, float* y, int batch,
               LayerScratch* scratch) const override;
  void Backward(const float* params, const float* x, const float* y, const float* dy, float* dx,
                float* dparams, int batch, LayerScratch* scratch) const override;

 private:
  Shape shape_;
  Activation kind_;
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_ACTIVATION_H_
