// The DNF state after a clipped step (docs/src/theory.md §9.3, beyond the paper), as
// nfdi.control.dnf_realign.realigned_state computes it: after a step whose torque u_c the
// actuators clipped to u, the DNF state moves by its own model's one-step response to the
// torque it did not get,
//
//   q̂̇(k+1) ← q̂̇(k+1) + M̂⁻¹ (u − u_c),   M̂ = Σ_i θ_i (M_i^0 + ΔM̂_i) of step k,
//
// skipped where M̂'s symmetric part is not positive definite (a Cholesky factorization fails,
// as numpy.linalg.cholesky does) or the solve is not finite. The solve is LU with partial
// pivoting (LAPACK dgesv's, numpy.linalg.solve's), on buffers allocated at construction.
#pragma once

#include <vector>

namespace nfdi {

class Realignment {
 public:
  explicit Realignment(int n);
  // M̂ = M_prior + M_weights (Σθ_i M_i^0 and Σθ_i ΔM̂_i, each n × n column-major with leading
  // dimension ld); missing = u − u_c (n). Writes dv = M̂⁻¹ missing (n) and returns true, or
  // returns false (dv unspecified) where M̂'s symmetric part is not positive definite or dv
  // is not finite.
  bool velocity_change(const double* M_prior, const double* M_weights, int ld,
                       const double* missing, double* dv) noexcept;

 private:
  bool symmetric_part_positive_definite() noexcept;
  int n_;
  std::vector<double> A_, L_;  // row-major n × n: M̂ (then its LU factors), Cholesky factor
  std::vector<int> pivot_;
};

}  // namespace nfdi
