#include "models/nn/q_network.h"

#include <algorithm>
#include <random>

#include "models/nn/activation.h"
#include "models/nn/conv2d.h"
#include "models/nn/denormals.h"
#include "models/nn/dense.h"
#include "models/nn/max_pool.h"

namespace radsearch::nn {
namespace {

void AddActivation(Activation a, Shape shape, std::vector<std::unique_ptr<Layer>>* layers) {
  if (a != Activation::kLinear) layers->push_back(std::make_unique<ActivationLayer>(shape, a));
}

}  // namespace

absl::StatusOr<QNetwork> QNetwork::Create(const NetworkSpec& spec) {
  if (absl::Status s = spec.Validate(); !s.ok()) return s;
  auto arch = std::make_shared<Arch>();
  Shape shape{spec.input_height, spec.input_width, spec.input_channels};
  for (const ConvSpec& c : spec.convs) {
    arch->layers.push_back(std::make_unique<Conv2d>(shape, c.filters));
    shape = arch->layers.back()->output_shape();
    AddActivation(c.activation, shape, &arch->layers);
    if (c.pool) {
      arch->layers.push_back(std::make_unique<MaxPool2x2>(shape));
      shape = arch->layers.back()->output_shape();
    }
  }
  for (const DenseSpec& d : spec.dense) {
    arch->layers.push_back(std::make_unique<Dense>(shape, d.units));
    shape = arch->layers.back()->output_shape();
    AddActivation(d.activation, shape, &arch->layers);
  }
  arch->layers.push_back(std::make_unique<Dense>(shape, spec.num_actions));
  arch->first_conv = dynamic_cast<const Conv2d*>(arch->layers.front().get());
  int total = 0;
  for (const auto& layer : arch->layers) {
    arch->offsets.push_back(total);
    total += layer->param_count();
  }
  return QNetwork(std::make_shared<const NetworkSpec>(spec), std::move(arch),
                  total + spec.move_features);
}

void QNetwork::Init(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  const std::function<float()> uniform = [&]() { return dist(rng); };
  for (size_t i = 0; i < arch_->layers.size(); ++i) {
    arch_->layers[i]->Init(params_.data() + arch_->offsets[i], uniform);
  }
  if (spec_->move_features > 0) params_.back() = kInitialMoveFeatureWeight;
}

void QNetwork::Prepare(int batch, Workspace* ws) const {
  if (ws->batch == batch && ws->activations.size() == arch_->layers.size() + 1) return;
  ws->batch = batch;
  const auto& layers = arch_->layers;
  ws->activations.resize(layers.size() + 1);
  ws->scratch.resize(layers.size());
  size_t widest = static_cast<size_t>(layers.front()->input_shape().size());
  ws->activations[0].assign(widest * batch, 0.0f);
  for (size_t i = 0; i < layers.size(); ++i) {
    const size_t n = static_cast<size_t>(layers[i]->output_shape().size());
    widest = std::max(widest, n);
    ws->activations[i + 1].assign(n * batch, 0.0f);
  }
  ws->grad_a.assign(widest * batch, 0.0f);
  ws->grad_b.assign(widest * batch, 0.0f);
}

namespace {

// Planes (c, y, x) to channels-last (y, x, c), sample after sample.
void PlanesToChannelsLast(const float* in, int batch, int c, int hw, float* out) {
  for (int s = 0; s < batch; ++s) {
    const float* src = in + static_cast<size_t>(s) * c * hw;
    float* dst = out + static_cast<size_t>(s) * c * hw;
    for (int ch = 0; ch < c; ++ch) {
      for (int p = 0; p < hw; ++p) dst[p * c + ch] = src[ch * hw + p];
    }
  }
}

}  // namespace

const float* QNetwork::Forward(const float* input, int batch, Workspace* ws) const {
  const ScopedFlushDenormals flush;
  Prepare(batch, ws);
  const int c = spec_->input_channels;
  const int hw = spec_->input_height * spec_->input_width;
  const auto& layers = arch_->layers;
  size_t first = 0;
  ws->input_planar = arch_->first_conv != nullptr &&
                     arch_->first_conv->ForwardFromPlanes(
                         params_.data(), input, ws->activations[1].data(), batch, &ws->scratch[0]);
  if (ws->input_planar) {
    std::copy_n(input, static_cast<size_t>(batch) * c * hw, ws->activations[0].data());
    first = 1;
  } else {
    PlanesToChannelsLast(input, batch, c, hw, ws->activations[0].data());
  }
  for (size_t i = first; i < layers.size(); ++i) {
    layers[i]->Forward(params_.data() + arch_->offsets[i], ws->activations[i].data(),
                       ws->activations[i + 1].data(), batch, &ws->scratch[i]);
  }
  return ws->activations.back().data();
}

void QNetwork::Backward(const float* dq, Workspace* ws, float* grads) const {
  const ScopedFlushDenormals flush;
  const auto& layers = arch_->layers;
  const int batch = ws->batch;
  const float* dy = dq;
  for (size_t k = layers.size(); k-- > 0;) {
    float* dx =
        (k == 0) ? nullptr : (dy == ws->grad_a.data() ? ws->grad_b.data() : ws->grad_a.data());
    const float* x = ws->activations[k].data();
    if (k == 0 && ws->input_planar) {
      ws->input_nhwc.resize(ws->activations[0].size());
      PlanesToChannelsLast(x, batch, spec_->input_channels,
                           spec_->input_height * spec_->input_width, ws->input_nhwc.data());
      x = ws->input_nhwc.data();
    }
    layers[k]->Backward(params_.data() + arch_->offsets[k], x, ws->activations[k + 1].data(), dy,
                        dx, grads + arch_->offsets[k], batch, &ws->scratch[k]);
    dy = dx;
  }
}

double QNetwork::L2Loss() const {
  double sum = 0.0;
  for (size_t i = 0; i < arch_->layers.size(); ++i) {
    const float* w = params_.data() + arch_->offsets[i];
    const int n = arch_->layers[i]->l2_count();
    for (int j = 0; j < n; ++j) sum += double(w[j]) * w[j];
  }
  return 0.5 * sum;
}

void QNetwork::AddL2Gradient(float scale, float* grads) const {
  if (scale == 0.0f) return;
  for (size_t i = 0; i < arch_->layers.size(); ++i) {
    const int off = arch_->offsets[i];
    const int n = arch_->layers[i]->l2_count();
    Eigen::Map<Eigen::ArrayXf>(grads + off, n) +=
        scale * Eigen::Map<const Eigen::ArrayXf>(params_.data() + off, n);
  }
}

}  // namespace radsearch::nn
