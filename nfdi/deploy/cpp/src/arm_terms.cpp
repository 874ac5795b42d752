// The arm's dynamics terms at one state, in the control step: Pinocchio's precompiled crba,
// computeCoriolisMatrix and computeGeneralizedGravity (their Eigen::Ref signatures) on the
// Data allocated at construction.
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "arm_model.hpp"
#include "arm_model_impl.hpp"

namespace nfdi {

using ConstRef = Eigen::Ref<const Eigen::VectorXd>;  // Pinocchio's precompiled signatures

void ArmModel::terms(const double* q, const double* v, double* D, double* C,
                     double* g) noexcept {
  Impl& m = *impl_;
  const int n = n_;
  for (int i = 0; i < n; ++i) {
    m.q[i] = q[i];
    m.v[i] = v[i];
  }
  const ConstRef qr(m.q), vr(m.v);
  if (D) {
    pinocchio::crba(m.model, m.data, qr, pinocchio::Convention::LOCAL);  // upper triangle
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) D[a * n + b] = a <= b ? m.data.M(a, b) : m.data.M(b, a);
  }
  if (C) {
    pinocchio::computeCoriolisMatrix(m.model, m.data, qr, vr);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) C[a * n + b] = m.data.C(a, b);
  }
  if (g) {
    pinocchio::computeGeneralizedGravity(m.model, m.data, qr);
    for (int a = 0; a < n; ++a) g[a] = m.data.g[a];
  }
}

void ArmModel::raw_terms(const double* q, const double* v) noexcept {
  Impl& m = *impl_;
  for (int i = 0; i < n_; ++i) {
    m.q[i] = q[i];
    m.v[i] = v[i];
  }
  const ConstRef qr(m.q), vr(m.v);
  pinocchio::crba(m.model, m.data, qr, pinocchio::Convention::LOCAL);
  pinocchio::computeCoriolisMatrix(m.model, m.data, qr, vr);
  pinocchio::computeGeneralizedGravity(m.model, m.data, qr);
}

}  // namespace nfdi
