// Firing strengths θ(z) of a T-S rule base (docs/src/theory.md §2), as nfdi.fuzzy.rules
// computes them: memberships E_j1 = (z_j − z_j^min) / (z_j^max − z_j^min) (a true division,
// exact at the bounds) clipped to [0, 1], E_j2 = 1 − E_j1;
//   product:  rule i picks E_j1 where bit j of i is set (most significant bit ↔ premise 0),
//             θ_i = Π_j E_{j,s_j} (multiplied premise by premise, in order);
//   additive: θ_{2j} = E_j1 · (1/p), θ_{2j+1} = E_j2 · (1/p);
//   no premise: one rule, θ = (1).
#pragma once

#include <vector>

#include "data_file.hpp"

namespace nfdi {

class FiringStrengths {
 public:
  explicit FiringStrengths(const DnfData& d);
  int rules() const { return m_; }
  // θ (m) for z (p); returns the number of premises outside [z_min, z_max]
  int values(const double* z, double* theta) noexcept;

 private:
  int p_, m_;
  bool product_;
  std::vector<double> lo_, hi_, width_, e1_;
};

}  // namespace nfdi
