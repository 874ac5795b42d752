// The DNF law of docs/src/theory.md §3–§6 (nfdi.control.dnf_reference.ReferenceDNF, step for
// step), on buffers allocated once at construction.
//
// Per step k, with θ = θ(z(x(k))), M̂_i = M_i^0 + ΔM̂_i, Â_i = A_i^0 + ΔÂ_i, b̂_i = b_i^0 + Δb̂_i:
//
//   S = C (x − x_d),  S_0 = C (x̂ − x_d),  S_e = C x̃,  x̃ = x − x̂,  C = [Λ, I]    (5),(12),(18)
//   h  = (a Λ δ − I) q̇ + r̄ S + C (x_d(k) − x_d(k+1)),  r̄ = I − r                 (8)
//   ĥ  = (a Λ δ − I) q̂̇ + r̄_0 S_0 + C (x_d(k) − x_d(k+1)),  r̄_0 = I − r_0       (14)
//   h̄  = h + (r − r_0) S_0
//   u_Ic + u_Ia + u_p = −Σ θ_i (M̂_i h̄ + Â_i x + b̂_i)        (16), (20): the identity of §5
//   u_n = −p_a G sat(S_e / A),  p_a = Σ |y_j|,  A_l = α_M (p + g_l)² p_a / (2 r_l g_l)   (23)
//   u   = u_Ic + u_Ia + u_p + u_n                                                      (17)
//   Ŵ  ← Ŵ + η r S_e(k) Y(k−1)ᵀ [/ (1 + ‖Y(k−1)‖²)] + σ (W_0 − Ŵ),  Y = θ ⊗ φ        (25)
//   x̂(k+1) = [q̂ + a δ q̂̇;  r_0 S_0 − Λ (q̂(k+1) − q_d(k+1)) + q̇_d(k+1)]               (15)
//
// and, after a step whose torque u_c the actuators clipped to u (notify_applied, with
// after_clip "realign"; beyond the paper, theory.md §9.3), q̂̇(k+1) += M̂⁻¹ (u − u_c) with
// M̂ = Σ θ_i (M_i^0 + ΔM̂_i) of step k (realign.hpp).
//
// with φ = [h̄; x; 1] (so Y = [θ ⊗ h̄; θ ⊗ x; θ] of eq. (22), and p_a = ‖φ‖₁ since Σθ = 1).
//
// Storage: per rule i the block X_i = [M_i | A_i | b_i] (n × K, K = 3n + 1, column-major),
// the blocks of the priors and of Ŵ each one contiguous (n K × m) array, so that a blend
// Σ θ_i X_i and the learning update are one pass over each.
#pragma once

#include <memory>
#include <vector>

#include "arm_model.hpp"
#include "data_file.hpp"
#include "firing.hpp"
#include "premises.hpp"
#include "realign.hpp"

namespace nfdi {

class DnfLaw {
 public:
  explicit DnfLaw(const DnfData& d);  // builds the model; throws ModelError / DataError

  int n() const { return n_; }
  double delta() const { return delta_; }
  size_t weight_count() const { return static_cast<size_t>(n_) * K_ * m_; }
  const std::vector<double>& effort_limit() const { return effort_limit_; }

  // The step's status codes and messages: the law writes its message into `error`
  // (error_size bytes) without allocating. x, xd, xd1: 2n; u: n.
  int reset(const double* x0, const double* xd0, char* error, size_t error_size) noexcept;
  int step(long k, const double* x, const double* xd, const double* xd1, double* u,
           char* error, size_t error_size) noexcept;
  void notify_applied(const double* u) noexcept;
  void notify_saturation(bool saturated) noexcept { saturated_ = saturated; }

  // read-outs
  double weight_bound() const { return p_; }
  double vsc_gain() const { return h_; }
  double sector_scale() const { return last_scale_; }
  bool sector_hit() const { return last_hit_; }
  bool learning_frozen() const { return last_frozen_; }
  bool saturated() const { return saturated_; }
  bool realigned() const { return last_realigned_; }
  int premise_clipped() const { return last_clipped_; }
  long outside_box() const { return outside_; }
  long steps() const { return steps_; }
  const std::vector<double>& dnf_state() const { return x_hat_; }
  void weights_paper_layout(double* W) const;  // n × (3n+1) m, row-major
  void terms(double* u_Ic, double* u_Ia, double* u_p, double* u_n) const;

 private:
  void load_blocks(const DnfData& d);
  void reset_state(const double* x0);
  bool linear_part(const double* x, const double* xd, const double* xd1) noexcept;
  void blend_and_learn(bool learn_previous) noexcept;
  double update_direction(const double* phi, double Y2) noexcept;
  void learn(const double* theta, const double* phi, double Y2) noexcept;
  void vsc_and_torque(double* u) noexcept;

  // dimensions and constants
  int n_, m_, K_, nK_;
  double delta_;
  std::vector<double> lam_, r0_, r_, eta_, a_, ald_, a_delta_;  // ald = a λ δ − 1
  double alpha_M_, sigma_, alpha0_, p_start_, p_min_, p_max_, h_start_, h_min_, h_max_;
  bool adaptive_, derived_, normalized_, learning_, previous_, anti_windup_, realign_, use_un_,
      theta_measured_;
  std::vector<double> box_lo_, box_hi_, effort_limit_;

  std::unique_ptr<ArmModel> arm_;
  std::unique_ptr<Premises> premises_;
  std::unique_ptr<FiringStrengths> firing_;
  Realignment realignment_;

  // rule blocks (n K × m): priors [M0|A0|b0], Ŵ [ΔM̂|ΔÂ|Δb̂], W_0 (empty when 0), Ŵ(0)
  std::vector<double> P_, W_, W0_, W_start_;

  // the state of a run
  std::vector<double> x_hat_;       // x̂(k)
  std::vector<double> theta_prev_, phi_prev_;
  double Y2_prev_ = 0.0;
  bool have_prev_ = false;
  double p_ = 0.0, h_ = 0.0;        // weight bound p, VSC gain h
  bool saturated_ = false;          // the last notify said: clipped
  bool started_ = false;
  long outside_ = 0, steps_ = 0;
  std::vector<double> u_cmd_;       // u_c(k), the torque the last step asked for
  bool have_cmd_ = false;           // a step ran since the reset (u_cmd_ is its torque)
  std::vector<double> missing_, dv_;  // u − u_c and M̂⁻¹ (u − u_c) (notify_applied)

  // one step's values (scratch; the last step's, for the read-outs)
  std::vector<double> z_, theta_, phi_, phi_hat_, psi_, Bp_, Bw_, U_;
  std::vector<double> Se_, S0_, rSe_, eta_rSe_, x_next_, u_n_;
  double Y2_ = 0.0;                      // ‖Y(k)‖² (normalized law)
  std::vector<double> last_phi_hat_, last_psi_;  // φ̂, ψ of the last step that ran
  double last_scale_ = 0.0;
  bool last_hit_ = false, last_frozen_ = false, last_realigned_ = false;
  int last_clipped_ = 0;
};

}  // namespace nfdi
