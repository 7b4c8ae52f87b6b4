#include "models/nn/max_pool.h"

#include <algorithm>

namespace radsearch::nn {

// Channels-last windows: the four inputs of an output channel are c apart within a row,
// so each window is four contiguous channel vectors; the maximum is taken over them
// channel by channel (vectorised), and Backward finds the first input equal to it.
void MaxPool2x2::Forward(const float*, const float* x, float* y, int batch, LayerScratch*) const {
  const Shape out = output_shape();
  const int c = in_.channels;
  const int in_row = in_.width * c;
  for (int s = 0; s < batch; ++s) {
    const float* xs = x + static_cast<size_t>(s) * in_.size();
    float* ys = y + static_cast<size_t>(s) * out.size();
    for (int oy = 0; oy < out.height; ++oy) {
      for (int ox = 0; ox < out.width; ++ox) {
        const float* a = xs + (2 * oy) * in_row + 2 * ox * c;
        const float* b = a + in_row;
        float* o = ys + (oy * out.width + ox) * c;
        for (int ch = 0; ch < c; ++ch) {
          o[ch] = std::max(std::max(a[ch], a[c + ch]), std::max(b[ch], b[c + ch]));
        }
      }
    }
  }
}

void MaxPool2x2::Backward(const float*, const float* x, const float* y, const float* dy, float* dx,
                          float*, int batch, LayerScratch*) const {
  if (dx == nullptr) return;
  const Shape out = output_shape();
  const int c = in_.channels;
  const int in_row = in_.width * c;
  std::fill(dx, dx + static_cast<size_t>(in_.size()) * batch, 0.0f);
  for (int s = 0; s < batch; ++s) {
    const float* xs = x + static_cast<size_t>(s) * in_.size();
    float* dxs = dx + static_cast<size_t>(s) * in_.size();
    const float* ys = y + static_cast<size_t>(s) * out.size();
    const float* dys = dy + static_cast<size_t>(s) * out.size();
    for (int oy = 0; oy < out.height; ++oy) {
      for (int ox = 0; ox < out.width; ++ox) {
        const int base = (2 * oy) * in_row + 2 * ox * c;
        const int window[4] = {base, base + c, base + in_row, base + in_row + c};
        const int o = (oy * out.width + ox) * c;
        for (int ch = 0; ch < c; ++ch) {
          for (int k = 0; k < 4; ++k) {
            if (xs[window[k] + ch] == ys[o + ch]) {
              dxs[window[k] + ch] += dys[o + ch];
              break;
            }
          }
        }
      }
    }
  }
}

}  // namespace radsearch::nn
