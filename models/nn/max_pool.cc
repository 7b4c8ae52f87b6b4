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
  // Every input of a window is written below; only a dropped odd row or column needs zeros.
  if (in_.height % 2 != 0 || in_.width % 2 != 0) {
    std::fill(dx, dx + static_cast<size_t>(in_.size()) * batch, 0.0f);
  }
  for (int s = 0; s < batch; ++s) {
    const float* xs = x + static_cast<size_t>(s) * in_.size();
    float* dxs = dx + static_cast<size_t>(s) * in_.size();
    const float* ys = y + static_cast<size_t>(s) * out.size();
    const float* dys = dy + static_cast<size_t>(s) * out.size();
    for (int oy = 0; oy < out.height; ++oy) {
      for (int ox = 0; ox < out.width; ++ox) {
        const int base = (2 * oy) * in_row + 2 * ox * c;
        const float* a0 = xs + base;
        const float* a1 = a0 + c;
        const float* b0 = a0 + in_row;
        const float* b1 = b0 + c;
        float* da0 = dxs + base;
        float* da1 = da0 + c;
        float* db0 = da0 + in_row;
        float* db1 = db0 + c;
        const float* m = ys + (oy * out.width + ox) * c;
        const float* g = dys + (oy * out.width + ox) * c;
        // Branch-free "first input equal to the maximum", so that the loop vectorises.
        for (int ch = 0; ch < c; ++ch) {
          const bool t0 = a0[ch] == m[ch];
          const bool t1 = !t0 && a1[ch] == m[ch];
          const bool t2 = !t0 && !t1 && b0[ch] == m[ch];
          const bool t3 = !t0 && !t1 && !t2 && b1[ch] == m[ch];
          da0[ch] = t0 ? g[ch] : 0.0f;
          da1[ch] = t1 ? g[ch] : 0.0f;
          db0[ch] = t2 ? g[ch] : 0.0f;
          db1[ch] = t3 ? g[ch] : 0.0f;
        }
      }
    }
  }
}

}  // namespace radsearch::nn
