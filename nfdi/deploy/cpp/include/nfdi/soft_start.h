/*
 * The soft start of nfdi's closed loop (docs/src/theory.md §9.1), for a caller's loop: the
 * reference handed to nfdi_dnf_step begins at the *measured* initial state y(0) and blends
 * into the task reference x_d over T_s seconds,
 *
 *   x_r(t) = x_d(t) + [ε(t); ε̇(t)],   ε(t) = e_0 H_p(s) + ė_0 T_s H_v(s),   s = t / T_s,
 *   H_p(s) = 1 − 10 s³ + 15 s⁴ − 6 s⁵,   H_v(s) = s − 6 s³ + 8 s⁴ − 3 s⁵,
 *
 * with e_0 = y_q(0) − q_d(0), ė_0 = y_q̇(0) − q̇_d(0); ε ≡ 0 for t ≥ T_s. It is the loop's
 * policy, not the law's: nfdi's Python loop applies it with Scenario.soft_start = T_s, and a
 * caller that hands the law the raw x_d from a start away from it gets the first-second slam
 * of a one-step inversion of the whole initial error (the torque limit, at once).
 *
 *   double y0[2n] = measured state, xd0[2n] = x_d(0);
 *   nfdi_dnf_reset(c, y0, 2 * n, y0, 2 * n);             // x_r(0) = y(0)
 *   each step k:  xr_k = x_d(k δ), xr_k1 = x_d((k+1) δ);
 *                 nfdi_soft_start_blend(T_s, y0, xd0, 2 * n, k * δ, xr_k);
 *                 nfdi_soft_start_blend(T_s, y0, xd0, 2 * n, (k + 1) * δ, xr_k1);
 *                 nfdi_dnf_step(c, k, y, 2 * n, xr_k, 2 * n, xr_k1, 2 * n, tau, n);
 *
 * Real time: no allocation, no state, a fixed amount of work.
 */
#ifndef NFDI_SOFT_START_H
#define NFDI_SOFT_START_H

#include <stddef.h>

#include "nfdi/dnf.h"

#ifdef __cplusplus
extern "C" {
#endif

/* x_r(t) in place of x (2n = x_len): x[0..n) += ε(t), x[n..2n) += ε̇(t), from the measured
 * y0 (2n) and x_d(0) xd0 (2n) over duration = T_s > 0 s; x unchanged for t ≥ T_s (and for
 * T_s = 0: the raw start). Returns NFDI_OK, NFDI_E_NULL, NFDI_E_LENGTH (x_len odd or 0) or
 * NFDI_E_NONFINITE (T_s negative or not finite, t not finite; x unchanged). */
NFDI_API int nfdi_soft_start_blend(double duration, const double *y0, const double *xd0,
                                   size_t x_len, double t, double *x);

#ifdef __cplusplus
}
#endif

#endif /* NFDI_SOFT_START_H */
