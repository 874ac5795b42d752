#include "dnf_law.hpp"

#include <cmath>

#include "kernels.hpp"
#include "message.hpp"
#include "nfdi/dnf.h"

namespace nfdi {

namespace {

void check_robot(const DnfData& d, const ArmModel& arm) {
  if (arm.n() != d.n)
    throw DataError(NFDI_E_MISMATCH, "the URDF builds an arm of " + std::to_string(arm.n()) +
                                         " joints; the data file is for " + std::to_string(d.n));
  for (int j = 0; j < d.n; ++j)
    if (arm.joint_names()[j] != d.joint_names[j])
      throw DataError(NFDI_E_MISMATCH, "joint " + std::to_string(j) + " of the URDF's arm is '" +
                                           arm.joint_names()[j] + "'; the data file says '" +
                                           d.joint_names[j] + "'");
  const std::string mine = arm.fingerprint();
  if (mine != d.fingerprint)
    throw DataError(NFDI_E_MISMATCH,
                    "the URDF builds robot '" + d.robot_name + "' with fingerprint " + mine +
                        ", not " + d.fingerprint +
                        " as the data file says (another robot, or the URDF's joints, "
                        "inertias or gravity were edited): write the data directory again");
}

// the first entry of x, xd, xd1 (each 2n) that is not finite, as "x[3] = nan"
bool name_nonfinite(Message& msg, int two, const double* x, const double* xd,
                    const double* xd1) {
  const double* arrays[3] = {x, xd, xd1};
  const char* names[3] = {"x", "xd_k", "xd_k1"};
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < two; ++i)
      if (!std::isfinite(arrays[a][i])) {
        msg.text(names[a]).text("[").integer(i).text("] = ").number(arrays[a][i]);
        return true;
      }
  return false;
}

}  // namespace

DnfLaw::DnfLaw(const DnfData& d)
    : n_(d.n), m_(d.m), K_(3 * d.n + 1), nK_(d.n * (3 * d.n + 1)), delta_(d.delta),
      lam_(d.lam), r0_(d.r0), r_(d.r), eta_(d.eta), a_(d.a), ald_(d.n), a_delta_(d.n),
      alpha_M_(d.alpha_M), sigma_(d.sigma), alpha0_(d.alpha0), p_start_(d.p_start),
      p_min_(d.p_min), p_max_(d.p_max), h_start_(d.h_start), h_min_(d.h_min), h_max_(d.h_max),
      adaptive_(d.adaptive), derived_(d.derived),
      normalized_(d.learning_law == LearningLaw::Normalized),
      learning_(d.learning_law != LearningLaw::Off), previous_(d.previous_regressor),
      anti_windup_(d.anti_windup), realign_(d.realign), use_un_(d.use_un), theta_measured_(d.theta_measured),
      box_lo_(d.box_lower), box_hi_(d.box_upper), effort_limit_(d.effort_limit),
      realignment_(d.n) {
  arm_.reset(new ArmModel(d.urdf_xml, d.locked));
  check_robot(d, *arm_);
  premises_.reset(new Premises(d, *arm_));
  firing_.reset(new FiringStrengths(d));
  for (int l = 0; l < n_; ++l) {
    ald_[l] = a_[l] * lam_[l] * delta_ - 1.0;  // a Λ δ − I
    a_delta_[l] = a_[l] * delta_;
  }
  load_blocks(d);
  const int two = 2 * n_;
  x_hat_.assign(two, 0.0);
  x_next_.assign(two, 0.0);
  theta_prev_.assign(m_, 0.0);
  theta_.assign(m_, 0.0);
  phi_prev_.assign(K_, 0.0);
  phi_.assign(K_, 0.0);
  phi_hat_.assign(K_, 0.0);
  psi_.assign(K_, 0.0);
  last_phi_hat_.assign(K_, 0.0);
  last_psi_.assign(K_, 0.0);
  z_.assign(d.p > 0 ? d.p : 1, 0.0);
  Bp_.assign(nK_, 0.0);
  Bw_.assign(nK_, 0.0);
  U_.assign(nK_, 0.0);
  for (auto* v : {&Se_, &S0_, &rSe_, &eta_rSe_, &u_n_, &u_cmd_, &missing_, &dv_})
    v->assign(n_, 0.0);
  W_ = W_start_;
  p_ = p_start_;
  h_ = h_start_;
}

// Block i, entry (a, c) of [M | A | b] at i n K + a + n c; the paper's layout of Ŵ (eq. (22))
// has ΔM̂_i's column c at i n + c, ΔÂ_i's at m n + 2 n i + (c − n), Δb̂_i at 3 m n + i.
void DnfLaw::load_blocks(const DnfData& d) {
  const int n = n_, m = m_, nr = K_ * m_;
  P_.assign(static_cast<size_t>(nK_) * m, 0.0);
  W_start_.assign(P_.size(), 0.0);
  if (!d.W0.empty()) W0_.assign(P_.size(), 0.0);
  for (int i = 0; i < m; ++i)
    for (int a = 0; a < n; ++a)
      for (int c = 0; c < K_; ++c) {
        const size_t at = static_cast<size_t>(i) * nK_ + a + static_cast<size_t>(n) * c;
        int col;
        if (c < n) {
          P_[at] = d.M0[(static_cast<size_t>(i) * n + a) * n + c];
          col = i * n + c;
        } else if (c < 3 * n) {
          P_[at] = d.A0[(static_cast<size_t>(i) * n + a) * 2 * n + (c - n)];
          col = m * n + 2 * n * i + (c - n);
        } else {
          P_[at] = d.b0[static_cast<size_t>(i) * n + a];
          col = 3 * m * n + i;
        }
        W_start_[at] = d.W_start[static_cast<size_t>(a) * nr + col];
        if (!W0_.empty()) W0_[at] = d.W0[static_cast<size_t>(a) * nr + col];
      }
}

void DnfLaw::weights_paper_layout(double* W) const {
  const int n = n_, m = m_, nr = K_ * m_;
  for (int i = 0; i < m; ++i)
    for (int a = 0; a < n; ++a)
      for (int c = 0; c < K_; ++c) {
        const int col = c < n ? i * n + c : c < 3 * n ? m * n + 2 * n * i + (c - n)
                                                      : 3 * m * n + i;
        W[static_cast<size_t>(a) * nr + col] =
            W_[static_cast<size_t>(i) * nK_ + a + static_cast<size_t>(n) * c];
      }
}

void DnfLaw::reset_state(const double* x0) {
  for (int i = 0; i < 2 * n_; ++i) x_hat_[i] = x0[i];
  W_ = W_start_;  // same size: a copy, no allocation
  p_ = p_start_;
  h_ = h_start_;
  have_prev_ = false;
  Y2_prev_ = 0.0;
  saturated_ = false;
  started_ = true;
  outside_ = 0;
  steps_ = 0;
  last_hit_ = last_frozen_ = last_realigned_ = false;
  last_clipped_ = 0;
  last_scale_ = 0.0;
  have_cmd_ = false;
  for (double& v : u_cmd_) v = 0.0;
}

int DnfLaw::reset(const double* x0, const double* xd0, char* error, size_t error_size) noexcept {
  Message msg(error, error_size);
  const double* arrays[2] = {x0, xd0};
  const char* names[2] = {"x0", "xd0"};
  for (int a = 0; a < 2; ++a)
    for (int i = 0; i < 2 * n_; ++i)
      if (!std::isfinite(arrays[a][i])) {
        msg.text("nfdi_dnf_reset: ").text(names[a]).text("[").integer(i).text("] = ")
            .number(arrays[a][i])
            .text(" is not finite; the controller was not reset - pass a finite state");
        return NFDI_E_NONFINITE;
      }
  reset_state(x0);
  return NFDI_OK;
}

// S_e, S_0, η r S_e, r S_e, φ = [h̄; x; 1], φ̂ = [ĥ; x̂; 1], ψ = [(aΛδ − I) q̇_e + r̄ S_e; x̃; 0]
// and x̂(k+1) (nfdi.control.dnf_layout.linear_map's rows); false when their squared norm is
// not finite (a NaN/inf input, or entries so large that the law's products overflow).
bool DnfLaw::linear_part(const double* x, const double* xd, const double* xd1) noexcept {
  const int n = n_;
  const double* xh = x_hat_.data();
  double sumsq = 2.0;  // the 1 of φ̂ and of φ
  for (int l = 0; l < n; ++l) {
    const double q = x[l], v = x[n + l], qh = xh[l], vh = xh[n + l];
    const double qd = xd[l], vd = xd[n + l], qd1 = xd1[l], vd1 = xd1[n + l];
    const double lam = lam_[l], r = r_[l], r0 = r0_[l], ald = ald_[l];
    const double Se = lam * (q - qh) + (v - vh);     // C x̃           (18)
    const double S0 = lam * (qh - qd) + (vh - vd);   // C (x̂ − x_d)   (12)
    const double S = lam * (q - qd) + (v - vd);      // C (x − x_d)    (5)
    const double Cdd = lam * (qd - qd1) + (vd - vd1);  // C (x_d(k) − x_d(k+1))
    const double h_hat = ald * vh + (1.0 - r0) * S0 + Cdd;          // ĥ  (14)
    const double psi = ald * (v - vh) + (1.0 - r) * Se;             // ψ's first block (20)
    const double h_bar = ald * v + (1.0 - r) * S + Cdd + (r - r0) * S0;  // h̄ = h + (r − r_0) S_0
    const double q_next = qh + a_delta_[l] * vh;                    // q̂(k+1)
    const double v_next = r0 * S0 - lam * (q_next - qd1) + vd1;     // q̂̇(k+1): S_0 → r_0 S_0
    Se_[l] = Se;
    S0_[l] = S0;
    rSe_[l] = r * Se;
    eta_rSe_[l] = eta_[l] * rSe_[l];
    phi_[l] = h_bar;
    phi_[n + l] = q;
    phi_[2 * n + l] = v;
    phi_hat_[l] = h_hat;
    phi_hat_[n + l] = qh;
    phi_hat_[2 * n + l] = vh;
    psi_[l] = psi;
    psi_[n + l] = q - qh;
    psi_[2 * n + l] = v - vh;
    x_next_[l] = q_next;
    x_next_[n + l] = v_next;
    sumsq += h_hat * h_hat + qh * qh + vh * vh + psi * psi + (q - qh) * (q - qh) +
             (v - vh) * (v - vh) + h_bar * h_bar + q * q + v * v + Se * Se + S0 * S0 + S * S +
             q_next * q_next + v_next * v_next + (qh - qd) * (qh - qd) +
             eta_rSe_[l] * eta_rSe_[l] + rSe_[l] * rSe_[l];
  }
  phi_[3 * n] = 1.0;
  phi_hat_[3 * n] = 1.0;
  psi_[3 * n] = 0.0;
  return sumsq < INFINITY;
}

// U = η r S_e ⊗ φ and the step size α (1/(1 + ‖Y‖²) for the normalized law) of an update
double DnfLaw::update_direction(const double* phi, double Y2) noexcept {
  const int n = n_;
  for (int c = 0; c < K_; ++c)
    for (int a = 0; a < n; ++a) U_[a + n * c] = eta_rSe_[a] * phi[c];
  return normalized_ ? 1.0 / (1.0 + Y2) : 1.0;
}

// Ŵ_i ← Ŵ_i + α θ_i U + σ (W_0,i − Ŵ_i) for every rule (theory.md §6, Y = θ ⊗ φ)
void DnfLaw::learn(const double* theta, const double* phi, double Y2) noexcept {
  const double alpha = update_direction(phi, Y2);
  const double* w0 = W0_.empty() ? nullptr : W0_.data();
  for (int i = 0; i < m_; ++i) {
    const size_t at = static_cast<size_t>(i) * nK_;
    learn_rule(nK_, W_.data() + at, w0 ? w0 + at : nullptr, U_.data(), alpha * theta[i],
               sigma_);
  }
}

// Bp = Σ θ_i [M_i^0 | A_i^0 | b_i^0], Bw = Σ θ_i [ΔM̂_i | ΔÂ_i | Δb̂_i]; with the previous
// regressor's learning update (S_e(k) with Y(k−1)) applied to each rule's block just before
// it is blended (one pass over Ŵ).
void DnfLaw::blend_and_learn(bool learn_previous) noexcept {
  double* Bp = Bp_.data();
  double* Bw = Bw_.data();
  for (int j = 0; j < nK_; ++j) Bp[j] = Bw[j] = 0.0;
  const double alpha = learn_previous ? update_direction(phi_prev_.data(), Y2_prev_) : 0.0;
  const double* w0 = W0_.empty() ? nullptr : W0_.data();
  for (int i = 0; i < m_; ++i) {
    const size_t at = static_cast<size_t>(i) * nK_;
    if (learn_previous)
      learn_and_blend_rule(nK_, W_.data() + at, w0 ? w0 + at : nullptr, U_.data(),
                           alpha * theta_prev_[i], sigma_, theta_[i], P_.data() + at, Bp, Bw);
    else
      blend_rule(nK_, theta_[i], P_.data() + at, W_.data() + at, Bp, Bw);
  }
}

// u = −(Bp + Bw) φ + u_n, the NF-VSC term u_n of (23)–(24) and the p/h adaptation (§5)
void DnfLaw::vsc_and_torque(double* u) noexcept {
  const int n = n_;
  double p_a = 0.0, phi2 = 0.0;
  for (int c = 0; c < K_; ++c) {
    p_a += std::fabs(phi_[c]);  // Σ|y_j| = Σθ · ‖φ‖₁ with Σθ = 1
    phi2 += phi_[c] * phi_[c];
  }
  double theta2 = 0.0;
  for (int i = 0; i < m_; ++i) theta2 += theta_[i] * theta_[i];
  Y2_ = normalized_ ? theta2 * phi2 : 0.0;  // ‖Y‖² = ‖θ‖² ‖φ‖²
  const double p = p_, h = h_;
  const double kappa = alpha_M_ * std::pow(p + h, 2.0) / (2.0 * (derived_ ? h - p : h));
  const double scale = kappa * p_a;  // A_l = scale / r_l
  const double inv = 1.0 / scale;
  const double c = -p_a * h;
  bool hit = false, nan = false;
  for (int a = 0; a < n; ++a) {
    double rp = 0.0, rw = 0.0;
    for (int k = 0; k < K_; ++k) {
      rp += Bp_[a + n * k] * phi_[k];
      rw += Bw_[a + n * k] * phi_[k];
    }
    double s = rSe_[a] * inv;  // s_e,l / A_l
    const double as = std::fabs(s);
    if (as > 1.0) {  // sat(s) = s / max(|s|, 1)
      hit = true;
      s = s / as;
    } else if (as != as) {
      nan = true;
    }
    u_n_[a] = use_un_ ? c * s : 0.0;
    u[a] = -(rp + rw) + u_n_[a];
  }
  if (nan && hit) {  // as nfdi's Python step: a NaN means no hit and no saturation
    hit = false;
    for (int a = 0; a < n; ++a) {
      const double un = use_un_ ? c * (rSe_[a] * inv) : 0.0;
      u[a] += un - u_n_[a];
      u_n_[a] = un;
    }
  }
  if (adaptive_) {
    if (hit) {
      p_ = std::fmin(p / alpha0_, p_max_);
      h_ = std::fmin(h / alpha0_, h_max_);
    } else {
      p_ = std::fmax(p * alpha0_, p_min_);
      h_ = std::fmax(h * alpha0_, h_min_);
    }
  }
  last_hit_ = hit;
  last_scale_ = scale;
}

int DnfLaw::step(long k, const double* x, const double* xd, const double* xd1, double* u,
                 char* error, size_t error_size) noexcept {
  Message msg(error, error_size);
  if (!started_) {
    int rc = reset(x, xd, error, error_size);
    if (rc != NFDI_OK) return rc;
  }
  const int n = n_;
  if (!linear_part(x, xd, xd1)) {
    msg.text("nfdi_dnf_step(k=").integer(k).text("): ");
    if (!name_nonfinite(msg, 2 * n, x, xd, xd1)) {
      double big = 0.0;
      for (int i = 0; i < 2 * n; ++i)
        big = std::fmax(big, std::fmax(std::fabs(x[i]), std::fmax(std::fabs(xd[i]),
                                                                  std::fabs(xd1[i]))));
      msg.text("the inputs are finite but so large (max |entry| = ").number(big)
          .text(") that the law's products overflow");
    } else {
      msg.text(" is not finite");
    }
    msg.text("; the step was refused and the controller's state (W, x_hat, p, h) is "
             "unchanged - check the measurement");
    return NFDI_E_NONFINITE;
  }
  if (!box_lo_.empty())
    for (int i = 0; i < 2 * n; ++i)
      if (!(box_lo_[i] <= x[i] && x[i] <= box_hi_[i])) {
        ++outside_;
        break;
      }
  premises_->values(theta_measured_ ? x : x_hat_.data(), z_.data());
  last_clipped_ = firing_->values(z_.data(), theta_.data());
  const bool frozen = saturated_ && anti_windup_;
  blend_and_learn(learning_ && previous_ && !frozen && have_prev_);
  vsc_and_torque(u);
  if (learning_ && !previous_ && !frozen) learn(theta_.data(), phi_.data(), Y2_);
  last_frozen_ = frozen && learning_;
  // commit: x̂(k+1), the regressor of this step for the next update, u(k)
  x_hat_.swap(x_next_);
  theta_prev_.swap(theta_);
  phi_prev_.swap(phi_);
  Y2_prev_ = Y2_;
  have_prev_ = true;
  last_phi_hat_.swap(phi_hat_);
  last_psi_.swap(psi_);
  ++steps_;
  bool finite = true;
  for (int a = 0; a < n; ++a) {
    u_cmd_[a] = u[a];
    finite = finite && std::isfinite(u[a]);
  }
  have_cmd_ = true;
  last_realigned_ = false;
  if (!finite) {
    msg.text("nfdi_dnf_step(k=").integer(k)
        .text("): the torque is not finite (the loop has diverged); stop the arm");
    return NFDI_E_OUTPUT;
  }
  return NFDI_OK;
}

// The applied torque u of the last period: saturated when it differs from the step's u_c in
// any entry (as nfdi's loop decides it); after a clip with after_clip "realign" the DNF
// state x̂(k+1) moves by M̂⁻¹ (u − u_c), M̂ = Σθ_i (M_i^0 + ΔM̂_i) = the first n columns of
// step k's blends Bp + Bw (realign.hpp).
void DnfLaw::notify_applied(const double* u) noexcept {
  const int n = n_;
  bool clipped = false;
  for (int a = 0; a < n; ++a) {
    missing_[a] = u[a] - u_cmd_[a];
    clipped = clipped || u[a] != u_cmd_[a];
  }
  saturated_ = clipped && have_cmd_;
  if (!(saturated_ && realign_) || last_realigned_) return;
  if (!realignment_.velocity_change(Bp_.data(), Bw_.data(), n, missing_.data(), dv_.data()))
    return;
  for (int a = 0; a < n; ++a) x_hat_[n + a] += dv_[a];
  last_realigned_ = true;
}

void DnfLaw::terms(double* u_Ic, double* u_Ia, double* u_p, double* u_n) const {
  // the last step's blends Bp, Bw (a refused step does not reach them) and its φ̂, ψ
  const int n = n_;
  const std::vector<double>& phi_hat_ = last_phi_hat_;
  const std::vector<double>& psi_ = last_psi_;
  for (int a = 0; a < n; ++a) {
    double ic = 0.0, ia = 0.0, up = 0.0;
    for (int k = 0; k < K_; ++k) {
      ic += Bp_[a + n * k] * phi_hat_[k];
      ia += Bw_[a + n * k] * phi_hat_[k];
      up += (Bp_[a + n * k] + Bw_[a + n * k]) * psi_[k];
    }
    u_Ic[a] = -ic;
    u_Ia[a] = -ia;
    u_p[a] = -up;
    u_n[a] = u_n_[a];
  }
}

}  // namespace nfdi
