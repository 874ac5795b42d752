// The soft start's reference blend (include/nfdi/soft_start.h), in the arithmetic of nfdi's
// Python loop (nfdi.sim.soft_start: the polynomials by Horner's rule from the highest power,
// as numpy's polyval, so the two blends agree to round-off).
#include "nfdi/soft_start.h"

#include <cmath>

namespace {

// H_p, H_v and their derivatives in s, coefficients of s⁰..s⁵ (include/nfdi/soft_start.h)
constexpr double kHp[6] = {1.0, 0.0, 0.0, -10.0, 15.0, -6.0};
constexpr double kHv[6] = {0.0, 1.0, 0.0, -6.0, 8.0, -3.0};

double horner(const double* c, int count, double s) {
  double value = c[count - 1];
  for (int i = count - 2; i >= 0; --i) value = c[i] + value * s;
  return value;
}

double derivative(const double* c, double s) {
  double d[5];
  for (int i = 1; i < 6; ++i) d[i - 1] = static_cast<double>(i) * c[i];
  return horner(d, 5, s);
}

}  // namespace

extern "C" int nfdi_soft_start_blend(double duration, const double* y0, const double* xd0,
                                     size_t x_len, double t, double* x) {
  if (!y0 || !xd0 || !x) return NFDI_E_NULL;
  if (x_len == 0 || x_len % 2 != 0) return NFDI_E_LENGTH;
  if (!std::isfinite(duration) || duration < 0.0 || !std::isfinite(t)) return NFDI_E_NONFINITE;
  if (!(t < duration)) return NFDI_OK;  // after the blend (and T_s = 0): x_d itself
  const size_t n = x_len / 2;
  const double T = duration;
  const double s = std::fmin(std::fmax(t / T, 0.0), 1.0);
  const double hp = horner(kHp, 6, s), hv = horner(kHv, 6, s);
  const double hp1 = derivative(kHp, s), hv1 = derivative(kHv, s);
  for (size_t l = 0; l < n; ++l) {
    const double e0 = y0[l] - xd0[l], ed0 = y0[n + l] - xd0[n + l];  // e_0, ė_0
    const double edT = ed0 * T;
    x[l] += e0 * hp + edT * hv;                   // ε
    x[n + l] += (e0 * hp1 + edT * hv1) / T;       // ε̇
  }
  return NFDI_OK;
}
