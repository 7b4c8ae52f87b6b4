// The Adam optimiser (Kingma & Ba), with TensorFlow's defaults.
#ifndef RADSEARCH_MODELS_NN_ADAM_H_
#define RADSEARCH_MODELS_NN_ADAM_H_

#include <cstdint>
#include <vector>

#include "models/nn/layer.h"

namespace radsearch::nn {

class Adam {
 public:
  struct Options {
    float learning_rate = 1e-3f;
    float beta1 = 0.9f;
    float beta2 = 0.999f;
    float epsilon = 1e-8f;  // TensorFlow's epsilon-hat (added to sqrt(v) with bias correction
                            // folded into the rate).
  };

  Adam(int size, Options options) : options_(options), m_(size, 0.0f), v_(size, 0.0f) {}

  // params -= lr_t * m / (sqrt(v) + eps), lr_t = lr * sqrt(1 - beta2^t) / (1 - beta1^t).
  void Step(float* params, const float* grads);

  std::int64_t steps() const { return t_; }
  const Options& options() const { return options_; }
  void set_learning_rate(float lr) { options_.learning_rate = lr; }

  // State for checkpoints.
  nn::FloatVector& m() { return m_; }
  nn::FloatVector& v() { return v_; }
  const nn::FloatVector& m() const { return m_; }
  const nn::FloatVector& v() const { return v_; }
  void set_steps(std::int64_t t) { t_ = t; }

 private:
  Options options_;
  nn::FloatVector m_;
  nn::FloatVector v_;
  std::int64_t t_ = 0;
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_ADAM_H_
