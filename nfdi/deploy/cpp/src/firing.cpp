#include "firing.hpp"

namespace nfdi {

FiringStrengths::FiringStrengths(const DnfData& d)
    : p_(d.p), m_(d.m), product_(d.structure == Structure::Product), lo_(d.z_lower),
      hi_(d.z_upper), width_(d.p), e1_(d.p) {
  for (int j = 0; j < p_; ++j) width_[j] = hi_[j] - lo_[j];
}

int FiringStrengths::values(const double* z, double* theta) noexcept {
  int clipped = 0;
  for (int j = 0; j < p_; ++j) {
    if (z[j] < lo_[j] || z[j] > hi_[j]) ++clipped;
    double e = (z[j] - lo_[j]) / width_[j];
    e1_[j] = e < 0.0 ? 0.0 : (e > 1.0 ? 1.0 : e);  // NaN stays NaN
  }
  if (product_) {
    for (int i = 0; i < m_; ++i) {
      double t = 1.0;
      for (int j = 0; j < p_; ++j) {
        const bool upper = (i >> (p_ - 1 - j)) & 1;
        const double f = upper ? e1_[j] : 1.0 - e1_[j];
        t = j == 0 ? f : t * f;
      }
      theta[i] = t;
    }
  } else {
    const double inv_p = 1.0 / p_;
    for (int j = 0; j < p_; ++j) {
      theta[2 * j] = e1_[j] * inv_p;
      theta[2 * j + 1] = (1.0 - e1_[j]) * inv_p;
    }
  }
  return clipped;
}

}  // namespace nfdi
