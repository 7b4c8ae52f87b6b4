// Fully connected layer y = W x + b.
#ifndef RADSEARCH_MODELS_NN_DENSE_H_
#define RADSEARCH_MODELS_NN_DENSE_H_

#include "models/nn/layer.h"

namespace radsearch::nn {

// Parameters: W [units x in.size()] column-major, then `units` biases. The weights take
// the L2 penalty.
class Dense final : public Layer {
 public:
  Dense(Shape in, int units) : in_(in), units_(units) {}
  Shape input_shape() const override { return in_; }
  Shape output_shape() const override { return {1, 1, units_}; }
  int param_count() const override { return units_ * in_.size() + units_; }
  int l2_count() const override { return units_ * in_.size(); }
  void Init(float* params, const std::function<float()>& uniform) const override;
  void Forward(const float* params, const float* x, float* y, int batch,
               LayerScratch* scratch) const override;
  void Backward(const float* params, const float* x, const float* y, const float* dy, float* dx,
                float* dparams, int batch, LayerScratch* scratch) const override;

 private:
  Shape in_;
  int units_;
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_DENSE_H_
