// Premise variables z(x) of the sector model (docs/src/theory.md §2, §8), as
// nfdi.fuzzy.premises computes them: entries of the nominal robot's D(q), C(q, q̇), g(q)
// (EntryPremises), or the paper's five closed-form premises of the two-link arm
// (PaperPremises). Evaluation allocates nothing.
#pragma once

#include <vector>

#include "arm_model.hpp"
#include "data_file.hpp"

namespace nfdi {

class Premises {
 public:
  Premises(const DnfData& d, ArmModel& arm);
  int count() const { return p_; }
  // z (p) at x = [q; q̇] (2n)
  void values(const double* x, double* z) noexcept;

 private:
  ArmModel& arm_;
  int n_, p_;
  PremiseKind kind_;
  std::vector<Entry> entries_;
  double c_[6];  // beta_c, beta_s, a4, b4, a5, b5
  bool need_D_ = false, need_C_ = false, need_g_ = false;
  std::vector<double> D_, C_, g_;
};

}  // namespace nfdi
