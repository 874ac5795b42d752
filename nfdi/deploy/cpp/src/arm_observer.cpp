// The arm as the velocity estimate's own model (docs/src/theory.md §9.9): the robot the DNF's
// physical priors were fitted to (its inertias replaced after the build) and its forward
// dynamics q̈ = aba(q, q̇, u) on the Data allocated at construction.
#include <pinocchio/algorithm/aba.hpp>

#include "arm_model.hpp"
#include "arm_model_impl.hpp"

namespace nfdi {

void ArmModel::set_inertias(const std::vector<double>& values) {
  if (values.size() != static_cast<size_t>(13 * n_))
    throw ModelError("the observer's inertias have " + std::to_string(values.size()) +
                     " numbers; 13 per joint (mass, centre of mass, 3 x 3 inertia) make " +
                     std::to_string(13 * n_));
  pinocchio::Model& model = impl_->model;
  for (int j = 1; j <= n_; ++j) {
    const double* v = values.data() + 13 * (j - 1);
    Eigen::Vector3d lever(v[1], v[2], v[3]);
    Eigen::Matrix3d inertia;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) inertia(a, b) = v[4 + 3 * a + b];
    model.inertias[j] = pinocchio::Inertia(v[0], lever, pinocchio::Symmetric3(inertia));
  }
  impl_->data = pinocchio::Data(model);
}

void ArmModel::acceleration(const double* q, const double* v, const double* u,
                            double* qdd) noexcept {
  Impl& m = *impl_;
  for (int i = 0; i < n_; ++i) {
    m.q[i] = q[i];
    m.v[i] = v[i];
    m.tau[i] = u[i];
  }
  using ConstRef = Eigen::Ref<const Eigen::VectorXd>;  // Pinocchio's precompiled signature
  const ConstRef qr(m.q), vr(m.v), tr(m.tau);
  pinocchio::aba(m.model, m.data, qr, vr, tr, pinocchio::Convention::LOCAL);
  for (int i = 0; i < n_; ++i) qdd[i] = m.data.ddq[i];
}

}  // namespace nfdi
