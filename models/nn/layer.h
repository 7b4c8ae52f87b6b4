// The layer interface of the Eigen CNN. Layers are stateless descriptions: parameters
// live in the caller's flat float vector and per-call buffers in a LayerScratch, so one
// network can run on several threads at once, each with its own scratch.
#ifndef RADSEARCH_MODELS_NN_LAYER_H_
#define RADSEARCH_MODELS_NN_LAYER_H_

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace radsearch::nn {

// Height x width x channels of one sample; stored channels-last (NHWC), so a dense
// layer sees a flat vector of size().
struct Shape {
  int height = 1;
  int width = 1;
  int channels = 1;
  int size() const { return height * width * channels; }
};

// The float buffers of the network (parameters, activations, gradients, optimiser state),
// aligned for Eigen's widest packets. Eigen's kernels treat the unaligned head of a buffer
// in scalar code and the rest in packets, whose rounding differs, so with ordinary heap
// alignment the same seed could train a slightly different model in another process (a
// different allocation history); with this alignment it trains the same one.
using FloatVector = std::vector<float, Eigen::aligned_allocator<float>>;

// Column-major matrices: a batch is a matrix with one column per sample.
using MatrixMap = Eigen::Map<Eigen::MatrixXf>;
using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXf>;

// Buffers a layer keeps between Forward and Backward for one batch.
struct LayerScratch {
  FloatVector a;           // e.g. a padded copy of the input
  FloatVector b;           // e.g. a transformed kernel
  FloatVector c;           // e.g. a padded gradient
  FloatVector planes;      // e.g. the input as padded planes (kept zero-bordered between calls)
  std::vector<int> index;  // e.g. max-pool argmax
};

class Layer {
 public:
  virtual ~Layer() = default;

  virtual Shape output_shape() const = 0;
  virtual Shape input_shape() const = 0;
  // Number of floats this layer owns in the flat parameter vector (0 for activations).
  virtual int param_count() const { return 0; }
  // Whether its weights get the L2 penalty (dense weight matrices only, not biases).
  virtual int l2_count() const { return 0; }

  // Glorot-uniform weights, zero biases (TensorFlow's defaults). `uniform` draws in [-1, 1).
  virtual void Init(float* /*params*/, const std::function<float()>& /*uniform*/) const {}

  // x: input_shape().size() x batch; y: output_shape().size() x batch.
  virtual void Forward(const float* params, const float* x, float* y, int batch,
                       LayerScratch* scratch) const = 0;

  // Given dy (dL/dy) and the x, y of the matching Forward, adds dL/dparams into dparams and
  // writes dL/dx into dx (skipped when dx is null).
  virtual void Backward(const float* params, const float* x, const float* y, const float* dy,
                        float* dx, float* dparams, int batch, LayerScratch* scratch) const = 0;
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_LAYER_H_
