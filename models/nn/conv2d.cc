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

namespace {

// Copies each sample into a zero border of one node: (h + 2) x (w + 2) x c, so that every
// 3 x 3 patch row is 3 * c contiguous floats.
void PadInput(const float* x, int batch, int h, int w, int c, nn::FloatVector* padded) {
  const int pw = w + 2;
  const size_t per = static_cast<size_t>(h + 2) * pw * c;
  padded->assign(per * batch, 0.0f);
  for (int s = 0; s < batch; ++s) {
    const float* xs = x + static_cast<size_t>(s) * h * w * c;
    float* ps = padded->data() + s * per;
    for (int y = 0; y < h; ++y) {
      std::copy_n(xs + static_cast<size_t>(y) * w * c, w * c,
                  ps + (static_cast<size_t>(y + 1) * pw + 1) * c);
    }
  }
}

// Direct convolution kernels. The weight layout [filters x 9c] column-major puts the
// `filters` weights of one patch element next to each other, so the inner loops run over
// output channels: with CO a compile-time 8 or 16 they become one vector register. CO = 0
// takes the channel count at run time.
struct Dims {
  int batch, h, w, c, co;
  int pw() const { return w + 2; }
  size_t per() const { return static_cast<size_t>(h + 2) * pw() * c; }
};

template <int CO>
using Vec = Eigen::Matrix<float, CO == 0 ? Eigen::Dynamic : CO, 1>;

// Output positions are taken kBlock at a time along a row: independent accumulators hide
// the FMA latency and each weight vector is loaded once for kBlock uses. With CO and C
// known at compile time (the common layer shapes) the patch loop unrolls fully; CO = 0
// and C = 0 take them at run time.
constexpr int kBlock = 6;

template <int CO, int C>
void ForwardKernel(const Dims& d, const float* weights, const float* bias, const float* padded,
                   float* y) {
  const int co = CO > 0 ? CO : d.co;
  const int c = C > 0 ? C : d.c;
  const int row = 3 * c;
  const Eigen::Map<const Vec<CO>> b(bias, co);
  Vec<CO> acc[kBlock];
  for (Vec<CO>& a : acc) a.resize(co);
  for (int s = 0; s < d.batch; ++s) {
    const float* ps = padded + s * d.per();
    for (int py = 0; py < d.h; ++py) {
      float* out_row = y + static_cast<size_t>(s * d.h + py) * d.w * co;
      for (int px = 0; px < d.w; px += kBlock) {
        const int n = std::min(kBlock, d.w - px);
        for (int p = 0; p < n; ++p) acc[p] = b;
        for (int dy = 0; dy < 3; ++dy) {
          const float* src = ps + (static_cast<size_t>(py + dy) * d.pw() + px) * c;
          const float* wk = weights + static_cast<size_t>(dy) * row * co;
          if (n == kBlock) {
            for (int j = 0; j < row; ++j) {
              const Eigen::Map<const Vec<CO>> wv(wk + j * co, co);
              for (int p = 0; p < kBlock; ++p) acc[p] += wv * src[p * c + j];
            }
          } else {
            for (int j = 0; j < row; ++j) {
              const Eigen::Map<const Vec<CO>> wv(wk + j * co, co);
              for (int p = 0; p < n; ++p) acc[p] += wv * src[p * c + j];
            }
          }
        }
        for (int p = 0; p < n; ++p) Eigen::Map<Vec<CO>>(out_row + (px + p) * co, co) = acc[p];
      }
    }
  }
}

// dL/dW, one patch row (ky) at a time so that its 3c weight-gradient vectors stay in
// registers over all positions.
template <int CO, int C>
void WeightGradKernel(const Dims& d, const float* padded, const float* dy, float* dw, float* db) {
  const int co = CO > 0 ? CO : d.co;
  const int c = C > 0 ? C : d.c;
  constexpr int kRow = C > 0 ? 3 * C : 1;
  const int row = 3 * c;
  Eigen::Map<Vec<CO>> bias_grad(db, co);
  std::vector<Vec<CO>> dynamic_acc(C > 0 ? 0 : row, Vec<CO>(co));
  Vec<CO> fixed_acc[kRow];
  Vec<CO>* acc = C > 0 ? fixed_acc : dynamic_acc.data();
  for (int ky = 0; ky < 3; ++ky) {
    for (int j = 0; j < row; ++j) acc[j].setZero(co);
    for (int s = 0; s < d.batch; ++s) {
      const float* ps = padded + s * d.per();
      for (int py = 0; py < d.h; ++py) {
        const float* g_row = dy + static_cast<size_t>(s * d.h + py) * d.w * co;
        const float* src_row = ps + static_cast<size_t>(py + ky) * d.pw() * c;
        for (int px = 0; px < d.w; ++px) {
          const Eigen::Map<const Vec<CO>> g(g_row + px * co, co);
          if (ky == 0) bias_grad += g;
          const float* src = src_row + px * c;
          for (int j = 0; j < row; ++j) acc[j] += g * src[j];
        }
      }
    }
    float* wk = dw + static_cast<size_t>(ky) * row * co;
    for (int j = 0; j < row; ++j) Eigen::Map<Vec<CO>>(wk + j * co, co) += acc[j];
  }
}

}  // namespace

namespace {

// ForwardKernel with the output channel count picked at compile time where it is common.
// The authors' network: conv 3 -> 8, conv 8 -> 16, and the input gradient 16 -> 8.
void Convolve(const Dims& d, const float* weights, const float* bias, const float* padded,
              float* y) {
  if (d.co == 8 && d.c == 3) return ForwardKernel<8, 3>(d, weights, bias, padded, y);
  if (d.co == 16 && d.c == 8) return ForwardKernel<16, 8>(d, weights, bias, padded, y);
  if (d.co == 8 && d.c == 16) return ForwardKernel<8, 16>(d, weights, bias, padded, y);
  if (d.co == 8) return ForwardKernel<8, 0>(d, weights, bias, padded, y);
  if (d.co == 16) return ForwardKernel<16, 0>(d, weights, bias, padded, y);
  return ForwardKernel<0, 0>(d, weights, bias, padded, y);
}

void WeightGrad(const Dims& d, const float* padded, const float* dy, float* dw, float* db) {
  if (d.co == 8 && d.c == 3) return WeightGradKernel<8, 3>(d, padded, dy, dw, db);
  if (d.co == 16 && d.c == 8) return WeightGradKernel<16, 8>(d, padded, dy, dw, db);
  if (d.co == 8) return WeightGradKernel<8, 0>(d, padded, dy, dw, db);
  if (d.co == 16) return WeightGradKernel<16, 0>(d, padded, dy, dw, db);
  return WeightGradKernel<0, 0>(d, padded, dy, dw, db);
}

}  // namespace

namespace {

// Few input channels (the first layer's 3 planes) leave most of a channel vector empty,
// so there the kernel runs over output positions instead: each input plane is padded on
// its own, a row of up to 16 outputs is one vector, and each of the 9c taps is one load
// shared by every output channel. kLanes - 2 is the widest row it takes.
constexpr int kLanes = 16;
using Lane = Eigen::Array<float, kLanes, 1>;

bool UsePlanar(const Dims& d) { return d.c <= 4 && d.w + 2 <= kLanes && (d.co == 8 || d.co == 16); }

// The padded planes of a batch: (h + 2) x (w + 2) per channel, channel after channel,
// sample after sample, plus slack at the end (rows are read 16 wide). The border stays
// zero between calls (only the interior is written), so the buffer is cleared only when
// its size changes. `planar_input`: x is in plane order (channel, row, column) rather
// than channels-last.
void BuildPlanes(const Dims& d, const float* x, bool planar_input, nn::FloatVector* planes) {
  const int pw = d.w + 2;
  const size_t plane = static_cast<size_t>(d.h + 2) * pw;
  const size_t size = plane * d.c * d.batch + kLanes;
  if (planes->size() != size) planes->assign(size, 0.0f);
  for (int s = 0; s < d.batch; ++s) {
    const float* xs = x + static_cast<size_t>(s) * d.h * d.w * d.c;
    float* ps = planes->data() + plane * d.c * s;
    if (planar_input) {
      for (int ci = 0; ci < d.c; ++ci) {
        for (int py = 0; py < d.h; ++py) {
          std::copy_n(xs + (static_cast<size_t>(ci) * d.h + py) * d.w, d.w,
                      ps + ci * plane + (py + 1) * pw + 1);
        }
      }
      continue;
    }
    for (int py = 0; py < d.h; ++py) {
      for (int px = 0; px < d.w; ++px) {
        for (int ci = 0; ci < d.c; ++ci)
          ps[ci * plane + (py + 1) * pw + px + 1] = xs[(py * d.w + px) * d.c + ci];
      }
    }
  }
}

template <int CO>
void PlanarForward(const Dims& d, const float* weights, const float* bias,
                   const nn::FloatVector& planes, float* y) {
  const int pw = d.w + 2;
  const size_t plane = static_cast<size_t>(d.h + 2) * pw;
  Lane acc[CO];
  for (int s = 0; s < d.batch; ++s) {
    const float* ps = planes.data() + plane * d.c * s;
    for (int py = 0; py < d.h; ++py) {
      for (int o = 0; o < CO; ++o) acc[o].setConstant(bias[o]);
      for (int ky = 0; ky < 3; ++ky) {
        for (int kx = 0; kx < 3; ++kx) {
          for (int ci = 0; ci < d.c; ++ci) {
            const Eigen::Map<const Lane, Eigen::Unaligned> v(ps + ci * plane + (py + ky) * pw + kx);
            const float* w = weights + static_cast<size_t>((ky * 3 + kx) * d.c + ci) * CO;
            for (int o = 0; o < CO; ++o) acc[o] += w[o] * v;
          }
        }
      }
      // Lanes (positions) to channels-last through a small buffer: whole-vector stores,
      // then a transposition the compiler vectorises, instead of one extraction per value.
      alignas(64) float rows[CO][kLanes];
      for (int o = 0; o < CO; ++o) Eigen::Map<Lane, Eigen::Aligned64>{rows[o]} = acc[o];
      float* out = y + static_cast<size_t>(s * d.h + py) * d.w * d.co;
      for (int px = 0; px < d.w; ++px) {
        for (int o = 0; o < CO; ++o) out[px * CO + o] = rows[o][px];
      }
    }
  }
}

}  // namespace

bool Conv2d::ForwardPlanar(const float* params, const float* x, bool planar_input, float* y,
                           int batch, LayerScratch* scratch) const {
  const Dims d{batch, in_.height, in_.width, in_.channels, filters_};
  if (!UsePlanar(d)) return false;
  BuildPlanes(d, x, planar_input, &scratch->planes);
  const float* bias = params + filters_ * patch();
  if (filters_ == 8) {
    PlanarForward<8>(d, params, bias, scratch->planes, y);
  } else {
    PlanarForward<16>(d, params, bias, scratch->planes, y);
  }
  scratch->a.clear();  // Backward pads the input itself.
  return true;
}

bool Conv2d::ForwardFromPlanes(const float* params, const float* planes, float* y, int batch,
                               LayerScratch* scratch) const {
  return ForwardPlanar(params, planes, /*planar_input=*/true, y, batch, scratch);
}

void Conv2d::Forward(const float* params, const float* x, float* y, int batch,
                     LayerScratch* scratch) const {
  if (ForwardPlanar(params, x, /*planar_input=*/false, y, batch, scratch)) return;
  const Dims d{batch, in_.height, in_.width, in_.channels, filters_};
  PadInput(x, batch, d.h, d.w, d.c, &scratch->a);
  Convolve(d, params, params + filters_ * patch(), scratch->a.data(), y);
}

void Conv2d::Backward(const float* params, const float* x, const float*, const float* dy, float* dx,
                      float* dparams, int batch, LayerScratch* scratch) const {
  const Dims d{batch, in_.height, in_.width, in_.channels, filters_};
  if (scratch->a.empty()) PadInput(x, batch, d.h, d.w, d.c, &scratch->a);
  const int k = patch();
  float* dw = dparams;
  float* db = dparams + filters_ * k;
  WeightGrad(d, scratch->a.data(), dy, dw, db);
  if (dx == nullptr) return;
  // dL/dx is a same-padded convolution of dL/dy with the kernel flipped in both axes and
  // its channel roles swapped: W'(ci; 8 - tap, co) = W(co; tap, ci).
  const int c = in_.channels;
  nn::FloatVector& flipped = scratch->b;
  flipped.assign(static_cast<size_t>(c) * 9 * filters_ + c, 0.0f);  // + zero bias
  for (int tap = 0; tap < 9; ++tap) {
    for (int ci = 0; ci < c; ++ci) {
      for (int o = 0; o < filters_; ++o) {
        flipped[((8 - tap) * filters_ + o) * c + ci] = params[(tap * c + ci) * filters_ + o];
      }
    }
  }
  nn::FloatVector& padded_dy = scratch->c;
  PadInput(dy, batch, d.h, d.w, filters_, &padded_dy);
  const Dims back{batch, d.h, d.w, filters_, c};
  Convolve(back, flipped.data(), flipped.data() + static_cast<size_t>(c) * 9 * filters_,
           padded_dy.data(), dx);
}

}  // namespace radsearch::nn
