#include "models/nn/max_pool.h"

#include <algorithm>

namespace radsearch::nn {

void MaxPool2x2::Forward(const float*, const float* x, float* y, int batch,
                         LayerScratch* scratch) const {
  const Shape out = output_shape();
  const int c = in_.channels;
  scratch->index.resize(static_cast<size_t>(out.size()) * batch);
  int* arg = scratch->index.data();
  for (int s = 0; s < batch; ++s) {
    const float* xs = x + static_cast<size_t>(s) * in_.size();
    float* ys = y + static_cast<size_t>(s) * out.size();
    int* as = arg + static_cast<size_t>(s) * out.size();
    for (int oy = 0; oy < out.height; ++oy) {
      for (int ox = 0; ox < out.width; ++ox) {
        for (int ch = 0; ch < c; ++ch) {
          int best = ((2 * oy) * in_.width + 2 * ox) * c + ch;
          for (int k = 1; k < 4; ++k) {
            const int i = ((2 * oy + k / 2) * in_.width + 2 * ox + k % 2) * c + ch;
            if (xs[i] > xs[best]) best = i;
          }
          const int o = (oy * out.width + ox) * c + ch;
          ys[o] = xs[best];
          as[o] = best;
        }
      }
    }
  }
}

void MaxPool2x2::Backward(const float*, const float*, const float*, const float* dy, float* dx,
                          float*, int batch, LayerScratch* scratch) const {
  if (dx == nullptr) return;
  const int out_size = output_shape().size();
  std::fill(dx, dx + static_cast<size_t>(in_.size()) * batch, 0.0f);
  const int* arg = scratch->index.data();
  for (int s = 0; s < batch; ++s) {
    float* dxs = dx + static_cast<size_t>(s) * in_.size();
    const float* dys = dy + static_cast<size_t>(s) * out_size;
    const int* as = arg + static_cast<size_t>(s) * out_size;
    for (int o = 0; o < out_size; ++o) dxs[as[o]] += dys[o];
  }
}

}  // namespace radsearch::nn
