/*
 * nfdi's DNF controller as a C library: the neuro-fuzzy dynamic-inversion adaptive law of
 * docs/src/theory.md §3–§6, read from the data directory `nfdi` wrote for one arm
 * (docs/src/deploy.md), stepped once per control period.
 *
 *   nfdi_dnf *c;
 *   char why[512];
 *   if (nfdi_dnf_create("ur5-dnf", &c, why, sizeof why) != NFDI_OK) { puts(why); exit(1); }
 *   nfdi_dnf_reset(c, x0, 2 * n, xd0, 2 * n);
 *   for (k = 0; ; ++k) {                       // every δ seconds
 *       // x = [q; q̇] measured now, xd_k = x_d(k), xd_k1 = x_d(k+1): the reference ONE
 *       // PERIOD AHEAD (the law inverts the model over the period to come)
 *       if (nfdi_dnf_step(c, k, x, 2 * n, xd_k, 2 * n, xd_k1, 2 * n, tau, n) != NFDI_OK)
 *           stop_the_arm(nfdi_dnf_last_error(c));
 *       apply(tau_applied = clip(tau));        // what the actuators really got
 *       nfdi_dnf_notify_applied(c, tau_applied, n);
 *   }
 *   nfdi_dnf_destroy(c);
 *
 * Real time: after nfdi_dnf_create returns, nfdi_dnf_reset, nfdi_dnf_step and
 * nfdi_dnf_notify_applied allocate no memory, throw no exception, take no lock and do no I/O;
 * each does a fixed amount of work (no iteration, no search; with the latency predictor at most
 * d + 1 forward-dynamics calls per step, L = d δ + ρ, fixed by the data file).
 * An instance holds all of its state: instances in different threads need no locking; one
 * instance must not be called from two threads at once. nfdi_dnf_create reads files and
 * allocates: call it before the loop.
 *
 * Floating point: nfdi_dnf_step and nfdi_dnf_notify_applied run with subnormal numbers
 * flushed to zero (x86: MXCSR FTZ and DAZ, the caller's MXCSR restored on return), so a
 * subnormal intermediate never takes the processor's slow path.
 *
 * Errors: every function returns NFDI_OK (0) or a negative nfdi_status; the instance's
 * nfdi_dnf_last_error names what was wrong (which input, which entry, which file field). A
 * refused nfdi_dnf_step or nfdi_dnf_reset leaves the controller's state (Ŵ, x̂, p, h) as it
 * was, so the caller can retry with a corrected input.
 */
#ifndef NFDI_DNF_H
#define NFDI_DNF_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(NFDI_DNF_BUILD) && defined(__GNUC__)
#define NFDI_API __attribute__((visibility("default")))
#else
#define NFDI_API
#endif

/* Return codes (0 or negative). */
typedef enum nfdi_status {
  NFDI_OK = 0,
  NFDI_E_NULL = -1,         /* a NULL pointer where an instance or an array was needed */
  NFDI_E_LENGTH = -2,       /* an array length that is not 2n (states) or n (torques) */
  NFDI_E_NONFINITE = -3,    /* a NaN/inf input, or one so large that the law's products
                               overflow (|x| ≳ 1e154): the step was refused, state unchanged */
  NFDI_E_FILE = -4,         /* a file of the data directory missing or unreadable */
  NFDI_E_FORMAT = -5,       /* a data file that is not valid (syntax, a missing field, a
                               wrong shape or value) */
  NFDI_E_UNSUPPORTED = -6,  /* a law choice, premise kind or format version this library
                               does not implement (named in the message) */
  NFDI_E_MISMATCH = -7,     /* the URDF does not build the robot the file was written for
                               (fingerprint, joints), or another law version */
  NFDI_E_MODEL = -8,        /* Pinocchio cannot build the model from the URDF */
  NFDI_E_OUTPUT = -9,       /* the step's torque is not finite (the loop has diverged); the
                               state has moved: stop the arm */
  NFDI_E_INTERNAL = -10     /* out of memory or an unexpected failure in nfdi_dnf_create */
} nfdi_status;

/* The version of the law this library implements (nfdi.control.dnf.LAW_VERSION) and of the
 * data file format it reads. nfdi_dnf_create refuses a data file of another law version. */
#define NFDI_DNF_LAW_VERSION 4
#define NFDI_DNF_FORMAT_VERSION 2

typedef struct nfdi_dnf nfdi_dnf;

/* Build a controller from the data directory `directory` (dnf.json and the URDF it names).
 * Checks the file, builds the reduced Pinocchio model from the URDF text nfdi checked (locked
 * joints at their recorded positions), recomputes the robot's fingerprint and refuses a
 * mismatch. On failure *out is NULL and, when error != NULL, the message is written to
 * error (at most error_size bytes, NUL-terminated). */
NFDI_API int nfdi_dnf_create(const char *directory, nfdi_dnf **out, char *error,
                             size_t error_size);
/* Free the controller (NULL is accepted). */
NFDI_API void nfdi_dnf_destroy(nfdi_dnf *c);

/* The message of the last failed call on c ("" after a success); valid until the next call. */
NFDI_API const char *nfdi_dnf_last_error(const nfdi_dnf *c);

NFDI_API int nfdi_dnf_joints(const nfdi_dnf *c);     /* n */
NFDI_API double nfdi_dnf_period(const nfdi_dnf *c);  /* δ in seconds */
NFDI_API int nfdi_dnf_law_version(void);             /* NFDI_DNF_LAW_VERSION */

/* Start a run at the measured state x0 = [q; q̇] (2n) with the reference x_d(0) (2n):
 * x̂(0) = x0, Ŵ(0) from the file, p, h at their start values, learning not frozen. */
NFDI_API int nfdi_dnf_reset(nfdi_dnf *c, const double *x0, size_t x0_len, const double *xd0,
                            size_t xd0_len);

/* One control step k: the torque u(k) (n) for the measured x(k) = [q; q̇] (2n), the reference
 * x_d(k) (2n) and the reference one period ahead x_d(k+1) (2n); then Ŵ, x̂, p, h move on.
 * A step before any reset resets at (x, xd_k) first. k is only reported in messages. */
NFDI_API int nfdi_dnf_step(nfdi_dnf *c, long k, const double *x, size_t x_len,
                           const double *xd_k, size_t xd_k_len, const double *xd_k1,
                           size_t xd_k1_len, double *tau_out, size_t tau_len);

/* The torque u (n) the actuators applied over the last period (after their clip). A u that
 * differs from the step's torque u_c in any entry counts as saturated: with anti-windup the
 * next learning update is skipped, and with after_clip "realign" (nfdi's default; the paper's
 * gains say "assigned") the DNF state for the next step moves by its own model's response to
 * the torque it did not get, q̂̇(k+1) += M̂⁻¹ (u − u_c) (once per step). Call it after every
 * step (a loop that never clips may skip it, unless the DNF runs the latency predictor or
 * the velocity estimate, whose models take these torques; the last call's flag holds until
 * the next). */
NFDI_API int nfdi_dnf_notify_applied(nfdi_dnf *c, const double *u, size_t u_len);

/* The same flag given directly (nonzero: clipped), for a caller that knows only whether. */
NFDI_API int nfdi_dnf_notify_saturation(nfdi_dnf *c, int saturated);

/* Read-outs of the controller's state, for logging and tests (not needed in the loop). */
typedef struct nfdi_dnf_status_info {
  double weight_bound;    /* p, the weight bound of eq. (24) (for the next step) */
  double vsc_gain;        /* h, G = h I of eq. (23) (for the next step) */
  double sector_scale;    /* A_l · r_l of the last step (A_l = sector_scale / r_l) */
  int sector_hit;         /* last step: some |s_e,l| > A_l */
  int learning_frozen;    /* last step: learning skipped (anti-windup after a clip) */
  int saturated;          /* the last notify_applied/notify_saturation said: clipped */
  int realigned;          /* the last notify_applied moved x̂ (after_clip "realign") */
  int premise_clipped;    /* last step: premises outside [z_min, z_max] */
  long outside_box;       /* steps of this run whose x lay outside the model's state box */
  long steps;             /* steps of this run */
} nfdi_dnf_status_info;

NFDI_API int nfdi_dnf_status(const nfdi_dnf *c, nfdi_dnf_status_info *out);
/* x̂ for the next step (2n). */
NFDI_API int nfdi_dnf_dnf_state(const nfdi_dnf *c, double *x_hat, size_t len);
/* Ŵ (n × (3n+1) m, row-major) in the paper's column order (eq. (22)). */
NFDI_API int nfdi_dnf_weights(const nfdi_dnf *c, double *W, size_t len);
NFDI_API size_t nfdi_dnf_weight_count(const nfdi_dnf *c);  /* n (3n+1) m */
/* The last step's terms (each n): u_Ic, u_Ia, u_p, u_n (u = u_Ic + u_Ia + u_p + u_n). */
NFDI_API int nfdi_dnf_terms(const nfdi_dnf *c, double *u_Ic, double *u_Ia, double *u_p,
                            double *u_n, size_t len);
/* The velocity estimate's q̌̇ and ď (each n) after the last step, when the data file's DNF runs
 * one (its encoder differences velocity: docs/src/theory.md §9.9); NFDI_E_UNSUPPORTED when it
 * does not. With the estimate, nfdi_dnf_step still takes the measurement x = [q_m; q̇_m]: the
 * library hands the law [q_m; q̌̇] itself, and nfdi_dnf_notify_applied feeds the observer. */
NFDI_API int nfdi_dnf_velocity_estimate(const nfdi_dnf *c, double *velocity,
                                        double *disturbance, size_t len);
/* The latency predictor's x̌(k) (2n) of the last step taken (x(0) after a reset), when the
 * data file's DNF was told its loop latency L (docs/src/theory.md §9.10); NFDI_E_UNSUPPORTED
 * when it was not. With the predictor, nfdi_dnf_step takes the delayed measurement (of the
 * state at t_k − L) and hands the law x̌(k): the DNF's own robot model run forward over
 * min(t_k, L) under the torques nfdi_dnf_notify_applied reported (call it every period). */
NFDI_API int nfdi_dnf_predicted_state(const nfdi_dnf *c, double *x_pred, size_t len);
/* The effort limits the law was told (n; +inf where unlimited), as the data file records. */
NFDI_API int nfdi_dnf_effort_limit(const nfdi_dnf *c, double *out, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* NFDI_DNF_H */
