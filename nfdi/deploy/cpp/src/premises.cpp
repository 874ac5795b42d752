#include "premises.hpp"

#include <cmath>

namespace nfdi {

Premises::Premises(const DnfData& d, ArmModel& arm)
    : arm_(arm), n_(d.n), p_(d.p), kind_(d.premise_kind), entries_(d.entries),
      D_(d.n * d.n), C_(d.n * d.n), g_(d.n) {
  for (int i = 0; i < 6; ++i) c_[i] = d.paper[i];
  for (const Entry& e : entries_) {
    need_D_ = need_D_ || e.group == 'D';
    need_C_ = need_C_ || e.group == 'C';
    need_g_ = need_g_ || e.group == 'g';
  }
}

void Premises::values(const double* x, double* z) noexcept {
  if (kind_ == PremiseKind::Paper) {
    // nfdi.fuzzy.premises.PaperPremises.values, operation for operation
    const double q1 = x[0], q2 = x[1], v1 = x[2], v2 = x[3];
    const double bc = c_[0], bs = c_[1], a4 = c_[2], b4 = c_[3], a5 = c_[4], b5 = c_[5];
    const double c2 = std::cos(q2), s2 = std::sin(q2);
    const double fp = bs * c2 - bc * s2;
    const double s = q1 + q2;
    z[0] = bc * c2 + bs * s2;
    z[1] = -fp * v2;
    z[2] = -fp * v1;
    z[3] = a4 * std::cos(s) + b4 * std::sin(s);
    z[4] = a5 * std::cos(q1) + b5 * std::sin(q1);
    return;
  }
  if (p_ == 0) return;
  arm_.terms(x, x + n_, need_D_ ? D_.data() : nullptr, need_C_ ? C_.data() : nullptr,
             need_g_ ? g_.data() : nullptr);
  for (int j = 0; j < p_; ++j) {
    const Entry& e = entries_[j];
    z[j] = e.group == 'D' ? D_[e.a * n_ + e.b] : e.group == 'C' ? C_[e.a * n_ + e.b] : g_[e.a];
  }
}

}  // namespace nfdi
