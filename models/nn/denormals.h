// Subnormal floats as zero while the network computes.
//
// Training drives some activations, gradients and Adam moments into the subnormal range
// (below 1.2e-38), where x86 arithmetic takes a microcode assist of about a hundred cycles
// per operation: a double-DQN update on the authors' network ran twice as slowly as with
// them flushed. Values that small are below anything the network can resolve, so the
// network's Forward, Backward and Adam's step run with flush-to-zero and
// denormals-are-zero set (TensorFlow's CPU kernels do the same) and restore the caller's
// floating-point mode when they return.
#ifndef RADSEARCH_MODELS_NN_DENORMALS_H_
#define RADSEARCH_MODELS_NN_DENORMALS_H_

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#define RADSEARCH_NN_HAVE_MXCSR 1
#endif

namespace radsearch::nn {

// Sets flush-to-zero and denormals-are-zero on this thread for the guard's lifetime. A
// no-op on targets without SSE (there the platform's default mode applies).
class ScopedFlushDenormals {
 public:
#ifdef RADSEARCH_NN_HAVE_MXCSR
  ScopedFlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFlushBits); }
  ~ScopedFlushDenormals() { _mm_setcsr(saved_); }
#else
  ScopedFlushDenormals() = default;
#endif
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

 private:
#ifdef RADSEARCH_NN_HAVE_MXCSR
  static constexpr unsigned kFlushBits = 0x8040;  // FTZ (bit 15) | DAZ (bit 6)
  unsigned saved_;
#endif
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_DENORMALS_H_
