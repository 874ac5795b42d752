// The C interface of include/nfdi/dnf.h over nfdi::DnfLaw: argument checks (NULL pointers,
// lengths) with their messages, the subnormal flush around the real-time calls, and the one
// place where exceptions (construction only) become status codes.
#include <cmath>
#include <cstring>
#include <memory>
#include <new>
#include <vector>
#include <string>

#include "data_file.hpp"
#include "dnf_law.hpp"
#include "fp_env.hpp"
#include "message.hpp"
#include "nfdi/dnf.h"
#include "latency_predictor.hpp"
#include "velocity_estimate.hpp"

struct nfdi_dnf {
  explicit nfdi_dnf(const nfdi::DnfData& d)
      : law(d), observer(d.estimate.on ? new nfdi::VelocityObserver(d) : nullptr),
        predictor(d.predictor.on ? new nfdi::LatencyPredictor(d) : nullptr),
        estimate(2 * static_cast<size_t>(d.n), 0.0), predicted(2 * static_cast<size_t>(d.n), 0.0),
        predicted_next(2 * static_cast<size_t>(d.n), 0.0) {
    error[0] = '\0';
  }
  nfdi::DnfLaw law;
  // the velocity estimate in front of the law (theory.md §9.9), null when the file has none
  std::unique_ptr<nfdi::VelocityObserver> observer;
  // the latency predictor between the estimate (or the measurement) and the law (§9.10)
  std::unique_ptr<nfdi::LatencyPredictor> predictor;
  std::vector<double> estimate;  // [q_m(k); q̌̇(k)], the law's input with the observer
  std::vector<double> predicted, predicted_next;  // x̌(k) of the last step taken, of this one
  bool observer_started = false;
  char error[512];
};

namespace {

void copy_message(char* out, size_t size, const std::string& text) {
  if (!out || size == 0) return;
  size_t len = text.size() < size - 1 ? text.size() : size - 1;
  std::memcpy(out, text.data(), len);
  out[len] = '\0';
}

int bad_length(nfdi_dnf* c, const char* call, const char* name, size_t got, long want,
               const char* what) {
  nfdi::Message(c->error, sizeof c->error)
      .text(call).text(": ").text(name).text(" has length ").integer(static_cast<long>(got))
      .text("; ").text(what).text(" has ").integer(want).text(" entries");
  return NFDI_E_LENGTH;
}

int null_argument(nfdi_dnf* c, const char* call, const char* name) {
  nfdi::Message(c->error, sizeof c->error).text(call).text(": ").text(name).text(" is NULL");
  return NFDI_E_NULL;
}

// |x| beyond which the law's products overflow (dnf.h: NFDI_E_NONFINITE)
constexpr double kLargest = 1e154;

// The step with the velocity estimate and/or the latency predictor: the measurement → the
// estimate [q_m(k); q̌̇(k)] → the prediction x̌(k) from it → the law. The observer and the
// predicted state move only when the law took the step (a refused step leaves them as they
// were; the predictor's torque history moves in notify_applied only).
int extended_step(nfdi_dnf* c, long k, const double* x, const double* xd_k,
                  const double* xd_k1, double* tau_out) noexcept {
  const int two = 2 * c->law.n();
  for (int i = 0; i < two; ++i)
    if (!std::isfinite(x[i]))  // the law refuses it and names the entry
      return c->law.step(k, x, xd_k, xd_k1, tau_out, c->error, sizeof c->error);
  for (int i = 0; i < two; ++i)
    if (std::fabs(x[i]) > kLargest) {  // the measured velocity too, though the law gets q̌̇
      nfdi::Message(c->error, sizeof c->error)
          .text("nfdi_dnf_step(k=").integer(k).text("): x[").integer(i).text("] = ")
          .number(x[i])
          .text(" is finite but so large that the law's products overflow; the step was "
                "refused and the controller's state is unchanged - check the measurement");
      return NFDI_E_NONFINITE;
    }
  const double* input = x;
  if (c->observer) {
    if (!c->observer_started) c->observer->reset(x);
    if (!c->observer->propose(x, c->estimate.data())) {
      nfdi::Message(c->error, sizeof c->error)
          .text("nfdi_dnf_step(k=").integer(k)
          .text("): the velocity estimate is not finite (the measurement jumped so far that "
                "the observer's model overflows); the step was refused and the controller's "
                "state is unchanged - check the measurement");
      return NFDI_E_NONFINITE;
    }
    input = c->estimate.data();
  }
  if (c->predictor) {
    if (!c->predictor->predict(input, c->predicted_next.data())) {
      nfdi::Message(c->error, sizeof c->error)
          .text("nfdi_dnf_step(k=").integer(k)
          .text("): the latency predictor's state is not finite (the predictor's model "
                "overflows from this measurement and the applied torques); the step was "
                "refused and the controller's state is unchanged - check the measurement");
      return NFDI_E_NONFINITE;
    }
    input = c->predicted_next.data();
  }
  int rc = c->law.step(k, input, xd_k, xd_k1, tau_out, c->error, sizeof c->error);
  if (rc == NFDI_OK || rc == NFDI_E_OUTPUT) {
    if (c->observer) {
      c->observer->commit();
      c->observer_started = true;
    }
    if (c->predictor) c->predicted.swap(c->predicted_next);
  }
  return rc;
}

}  // namespace

extern "C" {

int nfdi_dnf_create(const char* directory, nfdi_dnf** out, char* error, size_t error_size) {
  if (out) *out = nullptr;
  copy_message(error, error_size, "");
  if (!directory || !out) {
    copy_message(error, error_size, "nfdi_dnf_create: directory and out must not be NULL");
    return NFDI_E_NULL;
  }
  try {
    nfdi::DnfData data = nfdi::read_data_directory(directory);
    *out = new nfdi_dnf(data);
    return NFDI_OK;
  } catch (const nfdi::DataError& e) {
    copy_message(error, error_size, e.what());
    return e.status;
  } catch (const nfdi::ModelError& e) {
    copy_message(error, error_size, std::string(directory) + ": " + e.what());
    return NFDI_E_MODEL;
  } catch (const std::bad_alloc&) {
    copy_message(error, error_size, "nfdi_dnf_create: out of memory");
    return NFDI_E_INTERNAL;
  } catch (const std::exception& e) {
    copy_message(error, error_size, std::string("nfdi_dnf_create: ") + e.what());
    return NFDI_E_INTERNAL;
  } catch (...) {
    copy_message(error, error_size, "nfdi_dnf_create: unknown failure");
    return NFDI_E_INTERNAL;
  }
}

void nfdi_dnf_destroy(nfdi_dnf* c) { delete c; }

const char* nfdi_dnf_last_error(const nfdi_dnf* c) {
  return c ? c->error : "nfdi_dnf_last_error: the controller is NULL";
}

int nfdi_dnf_joints(const nfdi_dnf* c) { return c ? c->law.n() : NFDI_E_NULL; }

double nfdi_dnf_period(const nfdi_dnf* c) { return c ? c->law.delta() : 0.0; }

int nfdi_dnf_law_version(void) { return NFDI_DNF_LAW_VERSION; }

int nfdi_dnf_reset(nfdi_dnf* c, const double* x0, size_t x0_len, const double* xd0,
                   size_t xd0_len) {
  if (!c) return NFDI_E_NULL;
  c->error[0] = '\0';
  const long two = 2L * c->law.n();
  if (!x0) return null_argument(c, "nfdi_dnf_reset", "x0");
  if (!xd0) return null_argument(c, "nfdi_dnf_reset", "xd0");
  if (x0_len != size_t(two))
    return bad_length(c, "nfdi_dnf_reset", "x0", x0_len, two, "the state x = [q; qd]");
  if (xd0_len != size_t(two))
    return bad_length(c, "nfdi_dnf_reset", "xd0", xd0_len, two, "the reference x_d = [q_d; qd_d]");
  nfdi::FlushSubnormals flush;
  int rc = c->law.reset(x0, xd0, c->error, sizeof c->error);
  if (rc == NFDI_OK && c->observer) {
    c->observer->reset(x0);  // the law starts at the estimate of y(0), y(0) itself
    c->observer_started = true;
  }
  if (rc == NFDI_OK && c->predictor) {  // τ_0 = 0: nothing to predict, no torque applied
    c->predictor->reset();
    for (long i = 0; i < two; ++i) c->predicted[i] = x0[i];
  }
  return rc;
}

int nfdi_dnf_step(nfdi_dnf* c, long k, const double* x, size_t x_len, const double* xd_k,
                  size_t xd_k_len, const double* xd_k1, size_t xd_k1_len, double* tau_out,
                  size_t tau_len) {
  if (!c) return NFDI_E_NULL;
  c->error[0] = '\0';
  const long n = c->law.n(), two = 2 * n;
  const char* call = "nfdi_dnf_step";
  if (!x) return null_argument(c, call, "x");
  if (!xd_k) return null_argument(c, call, "xd_k");
  if (!xd_k1) return null_argument(c, call, "xd_k1");
  if (!tau_out) return null_argument(c, call, "tau_out");
  if (x_len != size_t(two)) return bad_length(c, call, "x", x_len, two, "the state x = [q; qd]");
  if (xd_k_len != size_t(two))
    return bad_length(c, call, "xd_k", xd_k_len, two, "the reference x_d(k) = [q_d; qd_d]");
  if (xd_k1_len != size_t(two))
    return bad_length(c, call, "xd_k1", xd_k1_len, two, "the reference x_d(k+1) = [q_d; qd_d]");
  if (tau_len != size_t(n)) return bad_length(c, call, "tau_out", tau_len, n, "the torque u");
  nfdi::FlushSubnormals flush;
  if (!c->observer && !c->predictor)
    return c->law.step(k, x, xd_k, xd_k1, tau_out, c->error, sizeof c->error);
  return extended_step(c, k, x, xd_k, xd_k1, tau_out);
}

int nfdi_dnf_notify_applied(nfdi_dnf* c, const double* u, size_t u_len) {
  if (!c) return NFDI_E_NULL;
  c->error[0] = '\0';
  if (!u) return null_argument(c, "nfdi_dnf_notify_applied", "u");
  if (u_len != size_t(c->law.n()))
    return bad_length(c, "nfdi_dnf_notify_applied", "u", u_len, c->law.n(), "the torque u");
  nfdi::FlushSubnormals flush;
  if (c->observer) c->observer->applied(u);  // the torque over the observer's next period
  if (c->predictor) c->predictor->record(u);  // u(k), held over [t_k, t_k+1)
  c->law.notify_applied(u);
  return NFDI_OK;
}

int nfdi_dnf_notify_saturation(nfdi_dnf* c, int saturated) {
  if (!c) return NFDI_E_NULL;
  c->error[0] = '\0';
  c->law.notify_saturation(saturated != 0);
  return NFDI_OK;
}

int nfdi_dnf_status(const nfdi_dnf* c, nfdi_dnf_status_info* out) {
  if (!c || !out) return NFDI_E_NULL;
  const nfdi::DnfLaw& law = c->law;
  out->weight_bound = law.weight_bound();
  out->vsc_gain = law.vsc_gain();
  out->sector_scale = law.sector_scale();
  out->sector_hit = law.sector_hit();
  out->learning_frozen = law.learning_frozen();
  out->saturated = law.saturated();
  out->realigned = law.realigned();
  out->premise_clipped = law.premise_clipped();
  out->outside_box = law.outside_box();
  out->steps = law.steps();
  return NFDI_OK;
}

int nfdi_dnf_dnf_state(const nfdi_dnf* c, double* x_hat, size_t len) {
  if (!c || !x_hat) return NFDI_E_NULL;
  const auto& s = c->law.dnf_state();
  if (len != s.size()) return NFDI_E_LENGTH;
  for (size_t i = 0; i < len; ++i) x_hat[i] = s[i];
  return NFDI_OK;
}

int nfdi_dnf_velocity_estimate(const nfdi_dnf* c, double* velocity, double* disturbance,
                               size_t len) {
  if (!c || !velocity || !disturbance) return NFDI_E_NULL;
  if (!c->observer) return NFDI_E_UNSUPPORTED;
  if (len != size_t(c->law.n())) return NFDI_E_LENGTH;
  for (size_t i = 0; i < len; ++i) {
    velocity[i] = c->observer->velocity()[i];
    disturbance[i] = c->observer->disturbance()[i];
  }
  return NFDI_OK;
}

int nfdi_dnf_predicted_state(const nfdi_dnf* c, double* x_pred, size_t len) {
  if (!c || !x_pred) return NFDI_E_NULL;
  if (!c->predictor) return NFDI_E_UNSUPPORTED;
  if (len != c->predicted.size()) return NFDI_E_LENGTH;
  for (size_t i = 0; i < len; ++i) x_pred[i] = c->predicted[i];
  return NFDI_OK;
}

size_t nfdi_dnf_weight_count(const nfdi_dnf* c) { return c ? c->law.weight_count() : 0; }

int nfdi_dnf_weights(const nfdi_dnf* c, double* W, size_t len) {
  if (!c || !W) return NFDI_E_NULL;
  if (len != c->law.weight_count()) return NFDI_E_LENGTH;
  c->law.weights_paper_layout(W);
  return NFDI_OK;
}

int nfdi_dnf_terms(const nfdi_dnf* c, double* u_Ic, double* u_Ia, double* u_p, double* u_n,
                   size_t len) {
  if (!c || !u_Ic || !u_Ia || !u_p || !u_n) return NFDI_E_NULL;
  if (len != size_t(c->law.n())) return NFDI_E_LENGTH;
  c->law.terms(u_Ic, u_Ia, u_p, u_n);
  return NFDI_OK;
}

int nfdi_dnf_effort_limit(const nfdi_dnf* c, double* out, size_t len) {
  if (!c || !out) return NFDI_E_NULL;
  const auto& e = c->law.effort_limit();
  if (len != e.size()) return NFDI_E_LENGTH;
  for (size_t i = 0; i < len; ++i) out[i] = e[i];
  return NFDI_OK;
}

}  // extern "C"
