#include "velocity_estimate.hpp"

#include <cmath>

#include "own_robot.hpp"

namespace nfdi {

VelocityObserver::VelocityObserver(const DnfData& d)
    : n_(d.n), periods_(d.estimate.periods), delta_(d.delta), l1_(d.estimate.l1),
      l2_(d.estimate.l2), l3_(d.estimate.l3), latency_(d.estimate.torque_latency),
      remainder_(d.estimate.remainder), q_(d.n, 0.0), v_(d.n, 0.0), d_(d.n, 0.0),
      u_(d.n, 0.0), q_next_(d.n, 0.0), v_next_(d.n, 0.0), d_next_(d.n, 0.0), a_(d.n, 0.0),
      ring_(d.estimate.torque_latency > 0 ? static_cast<size_t>(d.estimate.periods + 2) * d.n
                                          : 0, 0.0) {
  robot_ = build_own_robot(d.estimate.robot, d, "the velocity estimate");
}

void VelocityObserver::reset(const double* x0) noexcept {
  for (int i = 0; i < n_; ++i) {
    q_[i] = x0[i];
    v_[i] = x0[n_ + i];
    d_[i] = 0.0;
  }
  have_u_ = false;
  recorded_ = 0;
}

bool VelocityObserver::propose(const double* x, double* estimate) noexcept {
  const int n = n_;
  const double dl = delta_, half = 0.5 * dl * dl;
  if (!have_u_) {
    for (int i = 0; i < n; ++i) {
      q_next_[i] = x[i];
      v_next_[i] = v_[i];
      d_next_[i] = d_[i];
    }
  } else {
    robot_->acceleration(q_.data(), v_.data(), u_.data(), a_.data());
    for (int i = 0; i < n; ++i) {
      const double a = a_[i] + d_[i];
      const double eps = x[i] - ((q_[i] + dl * v_[i]) + half * a);
      q_next_[i] = x[i] - (1.0 - l1_) * eps;
      v_next_[i] = (v_[i] + dl * a) + l2_ * eps;
      d_next_[i] = d_[i] + l3_ * eps;
    }
  }
  bool finite = true;
  for (int i = 0; i < n; ++i) {
    estimate[i] = x[i];
    estimate[n + i] = v_next_[i];
    finite = finite && std::isfinite(x[i]) && std::isfinite(v_next_[i]);
  }
  return finite;
}

void VelocityObserver::commit() noexcept {
  q_.swap(q_next_);
  v_.swap(v_next_);
  d_.swap(d_next_);
}

const double* VelocityObserver::applied_back(long back) const {
  return ring_.data() + static_cast<size_t>((recorded_ - back) % (periods_ + 2)) * n_;
}

void VelocityObserver::applied(const double* u) noexcept {
  if (latency_ == 0.0) {
    for (int i = 0; i < n_; ++i) u_[i] = u[i];
    have_u_ = true;
    return;
  }
  double* slot = ring_.data() + static_cast<size_t>(recorded_ % (periods_ + 2)) * n_;
  for (int i = 0; i < n_; ++i) slot[i] = u[i];
  ++recorded_;
  if (recorded_ < periods_ + 1) return;  // no torque has reached the measurement yet
  const double* last = applied_back(periods_ + 1);  // u(k−1−d)
  if (remainder_ == 0.0 || recorded_ < periods_ + 2) {
    for (int i = 0; i < n_; ++i) u_[i] = last[i];
  } else {
    const double* before = applied_back(periods_ + 2);  // u(k−2−d)
    const double rho = remainder_, rest = delta_ - remainder_;
    for (int i = 0; i < n_; ++i) u_[i] = (rho * before[i] + rest * last[i]) / delta_;
  }
  have_u_ = true;
}

}  // namespace nfdi
