#include "latency_predictor.hpp"

#include <cmath>

#include "own_robot.hpp"

namespace nfdi {

namespace {
constexpr double kRound = 1e-9;  // nfdi.control.latency_predictor._ROUND
}

LatencyPredictor::LatencyPredictor(const DnfData& d)
    : n_(d.n), periods_(d.predictor.periods), delta_(d.delta), latency_(d.predictor.latency),
      remainder_(d.predictor.remainder),
      ring_(static_cast<size_t>(d.predictor.periods + 1) * d.n, 0.0), q_(d.n, 0.0),
      v_(d.n, 0.0), a_(d.n, 0.0) {
  robot_ = build_own_robot(d.predictor.robot, d, "the latency predictor");
}

void LatencyPredictor::reset() noexcept { k_ = 0; }

void LatencyPredictor::record(const double* u) noexcept {
  double* slot = ring_.data() + static_cast<size_t>(k_ % (periods_ + 1)) * n_;
  for (int i = 0; i < n_; ++i) slot[i] = u[i];
  ++k_;
}

const double* LatencyPredictor::torque(long back) const {
  return ring_.data() + static_cast<size_t>((k_ - back) % (periods_ + 1)) * n_;
}

void LatencyPredictor::advance(const double* u, double t) noexcept {
  robot_->acceleration(q_.data(), v_.data(), u, a_.data());
  const double half = 0.5 * t * t;
  for (int i = 0; i < n_; ++i) {
    q_[i] = (q_[i] + t * v_[i]) + half * a_[i];  // own_model.advance, in its order
    v_[i] = v_[i] + t * a_[i];
  }
}

bool LatencyPredictor::predict(const double* y, double* out) noexcept {
  const int n = n_;
  for (int i = 0; i < n; ++i) {
    q_[i] = y[i];
    v_[i] = y[n + i];
  }
  const long stored = k_ < periods_ + 1 ? k_ : periods_ + 1;
  if (static_cast<double>(k_) * delta_ <= latency_ * (1 + kRound)) {  // t_k ≤ L: from y(0)
    for (long back = stored; back >= 1; --back) advance(torque(back), delta_);
  } else {
    if (remainder_ > 0 && stored >= periods_ + 1) advance(torque(periods_ + 1), remainder_);
    for (long back = periods_ < stored ? periods_ : stored; back >= 1; --back)
      advance(torque(back), delta_);
  }
  bool finite = true;
  for (int i = 0; i < n; ++i) {
    out[i] = q_[i];
    out[n + i] = v_[i];
    finite = finite && std::isfinite(q_[i]) && std::isfinite(v_[i]);
  }
  return finite;
}

}  // namespace nfdi
