// The two passes of a step over the rule blocks (n K doubles per rule), as plain loops over
// contiguous arrays: the learning update of one rule's weights and the blend of one rule
// into the sums Σ θ_i X_i. Element by element (no sum reordered), so every instruction set
// gives the same bits; on x86-64 an AVX2 version is chosen at load time when the processor
// has it (GCC's target_clones), the baseline SSE2 version otherwise.
#pragma once

namespace nfdi {

// w ← (w + c U) + σ (w_0 − w) (w_0 = 0 when null), then Bw += t w and Bp += t p
void learn_and_blend_rule(int len, double* w, const double* w0, const double* U, double c,
                          double sigma, double t, const double* p, double* Bp,
                          double* Bw) noexcept;
// Bw += t w, Bp += t p
void blend_rule(int len, double t, const double* p, const double* w, double* Bp,
                double* Bw) noexcept;
// w ← (w + c U) + σ (w_0 − w)
void learn_rule(int len, double* w, const double* w0, const double* U, double c,
                double sigma) noexcept;

}  // namespace nfdi
