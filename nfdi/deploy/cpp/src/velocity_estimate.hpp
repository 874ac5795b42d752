// The velocity estimate of docs/src/theory.md §9.9 (nfdi.control.velocity_estimate.
// VelocityObserver, step for step): per joint x̌ = [q̌; q̌̇; ď] of an extended-state observer
// on the robot the DNF's physical priors were fitted to, fed the measured position q_m(k) and
// the torque u(k−1) the actuators applied:
//
//   predict:  a = f̂(q̌, q̌̇, u(k−1)) + ď,   f̂ = aba of the observer's robot
//   correct:  ε = q_m(k) − (q̌ + δ q̌̇ + ½ δ² a)
//             q̌ = q_m(k) − (1 − l₁) ε,   q̌̇ = q̌̇ + δ a + l₂ ε,   ď = ď + l₃ ε
//
// The law is handed [q_m(k); q̌̇(k)]. Before any torque was applied the estimate is the
// measurement (q̌ = q_m, q̌̇ as measured at the reset). propose() computes the estimate
// without moving the state; commit() moves it (the C interface commits only a step the law
// took, so a refused step leaves the observer as it was).
#pragma once

#include <memory>
#include <vector>

#include "arm_model.hpp"
#include "data_file.hpp"

namespace nfdi {

class VelocityObserver {
 public:
  // Builds the observer's robot (its URDF, locked joints, inertias) and checks its joints
  // and fingerprint against the file; throws DataError / ModelError.
  VelocityObserver(const DnfData& d);

  void reset(const double* x0) noexcept;                       // x0 = [q; q̇] (2n)
  bool propose(const double* x, double* estimate) noexcept;    // false: not finite
  void commit() noexcept;
  void applied(const double* u) noexcept;                      // u(k), n
  const std::vector<double>& velocity() const { return v_; }   // q̌̇
  const std::vector<double>& disturbance() const { return d_; }  // ď

 private:
  int n_;
  double delta_, l1_, l2_, l3_;
  std::unique_ptr<ArmModel> robot_;
  std::vector<double> q_, v_, d_, u_;             // q̌, q̌̇, ď, u(k−1)
  std::vector<double> q_next_, v_next_, d_next_, a_;
  bool have_u_ = false;
};

}  // namespace nfdi
