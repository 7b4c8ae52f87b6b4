// Element-wise activations.
#ifndef RADSEARCH_MODELS_NN_ACTIVATION_H_
#define RADSEARCH_MODELS_NN_ACTIVATION_H_

#include "models/nn/layer.h"

namespace radsearch::nn {

class Relu final : public Layer {
 public:
  explicit Relu(Shape shape) : shape_(shape) {}
  Shape input_shape() const override { return shape_; }
  Shape output_shape() const override { return shape_; }
  void Forward(const float* params, const float* x, float* y, int batch,
               LayerScratch* scratch) const override;
  // Uses y: the gradient passes where the output is positive.
  void Backward(const float* params, const float* x, const float* y, const float* dy, float* dx,
                float* dparams, int batch, LayerScratch* scratch) const override;

 private:
  Shape shape_;
};

class Sigmoid final : public Layer {
 public:
  explicit Sigmoid(Shape shape) : shape_(shape) {}
  Shape input_shape() const override { return shape_; }
  Shape output_shape() const override { return shape_; }
  void Forward(const float* params, const float* x, float* y, int batch,
               LayerScratch* scratch) const override;
  void Backward(const float* params, const float* x, const float* y, const float* dy, float* dx,
                float* dparams, int batch, LayerScratch* scratch) const override;

 private:
  Shape shape_;
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_ACTIVATION_H_
