#include "realign.hpp"

#include <cmath>

namespace nfdi {

Realignment::Realignment(int n) : n_(n), A_(n * n), L_(n * n), pivot_(n) {}

// Cholesky of S = (M̂ + M̂ᵀ)/2, column by column (LAPACK dpotrf's test: a pivot ≤ 0 or NaN
// fails)
bool Realignment::symmetric_part_positive_definite() noexcept {
  const int n = n_;
  for (int j = 0; j < n; ++j) {
    double d = A_[j * n + j];
    for (int k = 0; k < j; ++k) d -= L_[j * n + k] * L_[j * n + k];
    if (!(d > 0.0)) return false;
    const double ljj = std::sqrt(d);
    L_[j * n + j] = ljj;
    for (int i = j + 1; i < n; ++i) {
      double s = 0.5 * (A_[i * n + j] + A_[j * n + i]);
      for (int k = 0; k < j; ++k) s -= L_[i * n + k] * L_[j * n + k];
      L_[i * n + j] = s / ljj;
    }
  }
  return true;
}

bool Realignment::velocity_change(const double* M_prior, const double* M_weights, int ld,
                                  const double* missing, double* dv) noexcept {
  const int n = n_;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) A_[a * n + b] = M_prior[a + ld * b] + M_weights[a + ld * b];
  if (!symmetric_part_positive_definite()) return false;
  // LU with partial pivoting: P M̂ = L U, in place
  for (int j = 0; j < n; ++j) {
    int p = j;
    for (int i = j + 1; i < n; ++i)
      if (std::fabs(A_[i * n + j]) > std::fabs(A_[p * n + j])) p = i;
    pivot_[j] = p;
    if (p != j)
      for (int c = 0; c < n; ++c) {
        const double t = A_[j * n + c];
        A_[j * n + c] = A_[p * n + c];
        A_[p * n + c] = t;
      }
    const double d = A_[j * n + j];
    if (d == 0.0) return false;
    for (int i = j + 1; i < n; ++i) {
      const double f = A_[i * n + j] / d;
      A_[i * n + j] = f;
      for (int c = j + 1; c < n; ++c) A_[i * n + c] -= f * A_[j * n + c];
    }
  }
  for (int i = 0; i < n; ++i) dv[i] = missing[i];
  for (int j = 0; j < n; ++j)
    if (pivot_[j] != j) {
      const double t = dv[j];
      dv[j] = dv[pivot_[j]];
      dv[pivot_[j]] = t;
    }
  for (int i = 0; i < n; ++i)  // L y = P b (unit diagonal)
    for (int k = 0; k < i; ++k) dv[i] -= A_[i * n + k] * dv[k];
  for (int i = n - 1; i >= 0; --i) {  // U dv = y
    for (int k = i + 1; k < n; ++k) dv[i] -= A_[i * n + k] * dv[k];
    dv[i] /= A_[i * n + i];
  }
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(dv[i])) return false;
  return true;
}

}  // namespace nfdi
