// The latency predictor of docs/src/theory.md §9.10 (nfdi.control.latency_predictor.
// LatencyPredictor, step for step). Told the loop latency L = d δ + ρ (0 ≤ ρ < δ), the
// measurement y handed at t_k is of the state at t_k − L, and the torques applied since then
// already act on the arm. The predictor runs the DNF's own robot model (the robot its
// physical priors were fitted to) forward from y over τ_k = min(t_k, L) under the torques
// applied over [t_k − τ_k, t_k) (after the actuators' clip, as notify_applied reports them),
// one zero-order-hold step per held torque:
//
//   Φ_u^t(q, q̇):  a = f̂(q, q̇, u) (aba of the model robot),
//                  q⁺ = q + t q̇ + ½ t² a,   q̇⁺ = q̇ + t a
//   x̌(k) = Φ_{u(k−1)}^δ ∘ … ∘ Φ_{u(k−d)}^δ ∘ Φ_{u(k−d−1)}^ρ (y)    (t_k > L)
//   x̌(k) = Φ_{u(k−1)}^δ ∘ … ∘ Φ_{u(0)}^δ (y)                        (t_k ≤ L: y = y(0))
//
// The law is handed x̌(k) in place of the measurement. predict() reads the torque history
// and writes x̌ without moving any state; record() (the C interface's notify_applied) moves
// it. Everything is allocated at construction (a ring of d + 1 torques).
#pragma once

#include <memory>
#include <vector>

#include "arm_model.hpp"
#include "data_file.hpp"

namespace nfdi {

class LatencyPredictor {
 public:
  // Builds the predictor's robot (its URDF, locked joints, inertias) and checks its joints and
  // fingerprint against the file; throws DataError / ModelError.
  explicit LatencyPredictor(const DnfData& d);

  void reset() noexcept;                                     // no torque applied (t_0 = 0)
  void record(const double* u) noexcept;                     // u(k) applied over [t_k, t_k+1)
  // x̌(k) (2n) from the measurement y (2n); false: not finite (nothing else changes)
  bool predict(const double* y, double* out) noexcept;
  long recorded() const { return k_; }                       // torques recorded since reset

 private:
  const double* torque(long back) const;                     // u(k − back), back = 1 .. d + 1
  void advance(const double* u, double t) noexcept;          // Φ_u^t on q_, v_

  int n_, periods_;
  double delta_, latency_, remainder_;
  std::unique_ptr<ArmModel> robot_;
  std::vector<double> ring_;   // (d + 1) × n: the last d + 1 applied torques
  long k_ = 0;                 // torques recorded (t_k = k δ)
  std::vector<double> q_, v_, a_;
};

}  // namespace nfdi
