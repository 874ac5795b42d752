#include "kernels.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define NFDI_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define NFDI_CLONES
#endif

namespace nfdi {

NFDI_CLONES void learn_and_blend_rule(int len, double* __restrict w,
                                      const double* __restrict w0,
                                      const double* __restrict U, double c, double sigma,
                                      double t, const double* __restrict p,
                                      double* __restrict Bp, double* __restrict Bw) noexcept {
  if (w0) {
    for (int j = 0; j < len; ++j) {
      const double v = (w[j] + c * U[j]) + sigma * (w0[j] - w[j]);
      w[j] = v;
      Bw[j] += t * v;
      Bp[j] += t * p[j];
    }
  } else {
    for (int j = 0; j < len; ++j) {
      const double v = (w[j] + c * U[j]) + sigma * (0.0 - w[j]);
      w[j] = v;
      Bw[j] += t * v;
      Bp[j] += t * p[j];
    }
  }
}

NFDI_CLONES void blend_rule(int len, double t, const double* __restrict p,
                            const double* __restrict w, double* __restrict Bp,
                            double* __restrict Bw) noexcept {
  for (int j = 0; j < len; ++j) {
    Bw[j] += t * w[j];
    Bp[j] += t * p[j];
  }
}

NFDI_CLONES void learn_rule(int len, double* __restrict w, const double* __restrict w0,
                            const double* __restrict U, double c, double sigma) noexcept {
  if (w0) {
    for (int j = 0; j < len; ++j) w[j] = (w[j] + c * U[j]) + sigma * (w0[j] - w[j]);
  } else {
    for (int j = 0; j < len; ++j) w[j] = (w[j] + c * U[j]) + sigma * (0.0 - w[j]);
  }
}

}  // namespace nfdi
