#include "models/nn/conv2d.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace radsearch::nn {

void Conv2d::Init(float* params, const std::function<float()>& uniform) const {
  const float fan_in = static_cast<float>(patch());
  const float fan_out = static_cast<float>(9 * filters_);
  const float limit = std::sqrt(6.0f / (fan_in + fan_out));
  for (int i = 0; i < filters_ * patch(); ++i) params[i] = limit * uniform();
  std::fill(params + filters_ * patch(), params + param_count(), 0.0f);
}

void Conv2d::Forward(const float* params, const float* x, float* y, int batch,
                     LayerScratch* scratch) const {
  const int h = in_.height;
  const int w = in_.width;
  const int c = in_.channels;
  const int k = patch();
  const int n = batch * h * w;
  scratch->a.resize(static_cast<size_t>(k) * n);
  float* cols = scratch->a.data();
  // im2col: column (sample, y, x) holds the 3 x 3 x c patch around (y, x), zero outside.
  for (int s = 0; s < batch; ++s) {
    const float* xs = x + static_cast<size_t>(s) * h * w * c;
    for (int py = 0; py < h; ++py) {
      for (int px = 0; px < w; ++px) {
        float* col = cols + (static_cast<size_t>(s * h + py) * w + px) * k;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            float* dst = col + ((dy + 1) * 3 + (dx + 1)) * c;
            const int sy = py + dy;
            const int sx = px + dx;
            if (sy < 0 || sy >= h || sx < 0 || sx >= w) {
              std::memset(dst, 0, sizeof(float) * c);
            } else {
              std::memcpy(dst, xs + (sy * w + sx) * c, sizeof(float) * c);
            }
          }
        }
      }
    }
  }
  const ConstMatrixMap weights(params, filters_, k);
  const Eigen::Map<const Eigen::VectorXf> bias(params + filters_ * k, filters_);
  MatrixMap out(y, filters_, n);
  out.noalias() = weights * ConstMatrixMap(cols, k, n);
  out.colwise() += bias;
}

void Conv2d::Backward(const float* params, const float*, const float*, const float* dy, float* dx,
                      float* dparams, int batch, LayerScratch* scratch) const {
  const int h = in_.height;
  const int w = in_.width;
  const int c = in_.channels;
  const int k = patch();
  const int n = batch * h * w;
  const ConstMatrixMap cols(scratch->a.data(), k, n);
  const ConstMatrixMap grad_out(dy, filters_, n);
  MatrixMap grad_w(dparams, filters_, k);
  grad_w.noalias() += grad_out * cols.transpose();
  Eigen::Map<Eigen::VectorXf>(dparams + filters_ * k, filters_) += grad_out.rowwise().sum();
  if (dx == nullptr) return;
  scratch->b.resize(static_cast<size_t>(k) * n);
  MatrixMap grad_cols(scratch->b.data(), k, n);
  grad_cols.noalias() = ConstMatrixMap(params, filters_, k).transpose() * grad_out;
  // col2im: add each patch gradient back onto the input positions it came from.
  std::fill(dx, dx + static_cast<size_t>(batch) * h * w * c, 0.0f);
  const float* gc = scratch->b.data();
  for (int s = 0; s < batch; ++s) {
    float* dxs = dx + static_cast<size_t>(s) * h * w * c;
    for (int py = 0; py < h; ++py) {
      for (int px = 0; px < w; ++px) {
        const float* col = gc + (static_cast<size_t>(s * h + py) * w + px) * k;
        for (int dyy = -1; dyy <= 1; ++dyy) {
          const int sy = py + dyy;
          if (sy < 0 || sy >= h) continue;
          for (int dxx = -1; dxx <= 1; ++dxx) {
            const int sx = px + dxx;
            if (sx < 0 || sx >= w) continue;
            const float* src = col + ((dyy + 1) * 3 + (dxx + 1)) * c;
            float* dst = dxs + (sy * w + sx) * c;
            for (int ch = 0; ch < c; ++ch) dst[ch] += src[ch];
          }
        }
      }
    }
  }
}

}  // namespace radsearch::nn
