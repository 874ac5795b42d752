// The velocity estimate of docs/src/theory.md §9.9 (nfdi.control.velocity_estimate.
// VelocityObserver, step for step): per joint x̌ = [q̌; q̌̇; ď] of an extended-state observer
// on the robot the DNF's physical priors were fitted to, fed the measured position q_m(k) and
// the torque u(k−1) the actuators applied:
//
//   predict:  a = f̂(q̌, q̌̇, u(k−1)) + ď,   f̂ = aba of the observer's robot
//   correct:  ε = q_m(k) − (q̌ + δ q̌̇ + ½ δ² a)
//             q̌ = q_m(k) − (1 − l₁) ε,   q̌̇ = q̌̇ + δ a + l₂ ε,   ď = ď + l₃ ε
//
// Told the loop latency L = d δ + ρ (the DNF behind its latency predictor too), the
// measurement closes the period [t_k − L − δ, t_k − L], so the observer is fed the torque held
// over it (nfdi.control.velocity_estimate.VelocityEstimating._held_torque): after u(k−1) was
// applied, u(k−1−d), blended with u(k−2−d) over ρ, (ρ u(k−2−d) + (δ − ρ) u(k−1−d)) / δ; none
// before u(d) was applied.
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
  const double* applied_back(long back) const;    // u(k − back) of the ring, back ≥ 1

  int n_, periods_;
  double delta_, l1_, l2_, l3_, latency_, remainder_;
  std::unique_ptr<ArmModel> robot_;
  std::vector<double> q_, v_, d_, u_;             // q̌, q̌̇, ď, the torque of the period
  std::vector<double> q_next_, v_next_, d_next_, a_;
  std::vector<double> ring_;                      // with L > 0: the last d + 2 applied torques
  long recorded_ = 0;                             // torques applied since the reset
  bool have_u_ = false;
};

}  // namespace nfdi
