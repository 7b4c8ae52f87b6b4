// A convolutional Q-network on Eigen: Q(s, .) for the 4 moves from the search planes.
#ifndef RADSEARCH_MODELS_NN_Q_NETWORK_H_
#define RADSEARCH_MODELS_NN_Q_NETWORK_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "models/nn/conv2d.h"
#include "models/nn/layer.h"
#include "models/nn/network_spec.h"

namespace radsearch::nn {

// The network's architecture (shared, immutable) and its parameters (owned, one flat
// float vector). Copying a QNetwork copies the parameters and shares the layers, which
// is how the target network is made. Forward/Backward are const and thread-safe as long
// as each thread brings its own Workspace.
class QNetwork {
 public:
  // Buffers for one batch size; reused across calls.
  struct Workspace {
    int batch = 0;
    // The input and every layer's output. The input is channels-last (NHWC), or in the
    // caller's plane order when the first layer convolved the planes directly
    // (input_planar); Backward then makes the channels-last copy it needs in input_nhwc.
    std::vector<nn::FloatVector> activations;
    bool input_planar = false;
    nn::FloatVector input_nhwc;
    std::vector<LayerScratch> scratch;
    nn::FloatVector grad_a;
    nn::FloatVector grad_b;
  };

  // Fails on an invalid spec. The parameters start at zero; call Init().
  static absl::StatusOr<QNetwork> Create(const NetworkSpec& spec);

  const NetworkSpec& spec() const { return *spec_; }
  int input_size() const { return spec_->input_size(); }
  int num_actions() const { return spec_->num_actions; }
  int param_count() const { return static_cast<int>(params_.size()); }

  nn::FloatVector& params() { return params_; }
  const nn::FloatVector& params() const { return params_; }

  // The weight of the move feature (NetworkSpec::move_features): the last parameter.
  static constexpr float kInitialMoveFeatureWeight = -2.0f;
  float MoveFeatureWeight() const { return spec_->move_features > 0 ? params_.back() : 0.0f; }

  // Glorot-uniform weights and zero biases from a seeded generator; a move feature's weight
  // starts at kInitialMoveFeatureWeight (a move that shortens the expected path by one
  // gains 2 in score: the plain distance rule).
  void Init(std::uint64_t seed);

  // Q-values for `batch` inputs, each input_size() floats in plane order (channel, row,
  // column), as SearchState::WriteNetworkInput writes them. Returns num_actions() x batch
  // values (sample after sample) that live in `ws` until its next use.
  const float* Forward(const float* input, int batch, Workspace* ws) const;

  // Back-propagates dL/dQ (num_actions() x batch, for the batch of the latest Forward on
  // `ws`) and adds dL/dparams into `grads` (param_count() floats).
  void Backward(const float* dq, Workspace* ws, float* grads) const;

  // sum of squares of the weights that take the L2 penalty / 2, and its gradient times
  // `scale` added into `grads` (TensorFlow's l2_regularizer(scale)).
  double L2Loss() const;
  void AddL2Gradient(float scale, float* grads) const;

 private:
  struct Arch {
    std::vector<std::unique_ptr<Layer>> layers;
    std::vector<int> offsets;            // Each layer's first parameter.
    const Conv2d* first_conv = nullptr;  // layers[0] when it is a convolution.
  };
  QNetwork(std::shared_ptr<const NetworkSpec> spec, std::shared_ptr<const Arch> arch, int params)
      : spec_(std::move(spec)), arch_(std::move(arch)), params_(params, 0.0f) {}
  void Prepare(int batch, Workspace* ws) const;

  std::shared_ptr<const NetworkSpec> spec_;
  std::shared_ptr<const Arch> arch_;
  nn::FloatVector params_;
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_Q_NETWORK_H_
