// 3 x 3 convolution, stride 1, "same" zero padding, with direct kernels: vectorised over
// output channels, or over output positions for inputs of few channels (at these sizes
// im2col + GEMM spends most of its time copying).
#ifndef RADSEARCH_MODELS_NN_CONV2D_H_
#define RADSEARCH_MODELS_NN_CONV2D_H_

#include "models/nn/layer.h"

namespace radsearch::nn {

// Parameters: the weight matrix [filters x 9 * in.channels] (column-major; column index
// (dy * 3 + dx) * in.channels + c), then `filters` biases.
class Conv2d final : public Layer {
 public:
  Conv2d(Shape in, int filters) : in_(in), filters_(filters) {}

  Shape input_shape() const override { return in_; }
  Shape output_shape() const override { return {in_.height, in_.width, filters_}; }
  int param_count() const override { return filters_ * patch() + filters_; }
  void Init(float* params, const std::function<float()>& uniform) const override;
  void Forward(const float* params, const float* x, float* y, int batch,
               LayerScratch* scratch) const override;
  void Backward(const float* params, const float* x, const float* y, const float* dy, float* dx,
                float* dparams, int batch, LayerScratch* scratch) const override;
  // Forward from an input in plane order (channel, row, column; the network's input
  // layout) instead of channels-last, where this shape has the planar kernel; false
  // (nothing done) where it has not. Backward still takes the channels-last input.
  bool ForwardFromPlanes(const float* params, const float* planes, float* y, int batch,
                         LayerScratch* scratch) const;

 private:
  bool ForwardPlanar(const float* params, const float* x, bool planar_input, float* y, int batch,
                     LayerScratch* scratch) const;
  int patch() const { return 9 * in_.channels; }
  Shape in_;
  int filters_;  // At most 1024 (NetworkSpec::Validate).
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_CONV2D_H_
