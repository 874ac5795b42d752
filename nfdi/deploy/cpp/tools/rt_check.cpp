// The real-time checks of nfdi's C library (tests/deploy/test_deploy_realtime.py runs them):
//
//   nfdi_dnf_rt_check DATA_DIR REPLAY_FILE
//
// 1. allocations: every heap allocation of this thread is counted (alloc_counter.cpp) while
//    the controller is reset, stepped over the recorded run with notify_applied after each
//    step (the DNF state realigned after a clip: the count is printed), reset again, and
//    given bad inputs (NaN, inf, 1e308, wrong lengths, NULL); the
//    guarded build (NFDI_EIGEN_GUARD) also runs that region under Eigen's
//    set_is_malloc_allowed(false) with Eigen's asserts counted;
// 2. bad inputs: each returns its error code and leaves x̂, Ŵ, p, h, the flags, the velocity
//    estimate and the latency predictor's x̌ unchanged (those the data file's DNF runs);
// 3. threads: two instances stepped in two threads at once give, bit for bit, the torques and
//    the weights of one instance stepped alone;
// 4. the floating-point environment: the caller's MXCSR is the same after a step.
//
// Prints "name: value" lines and "result: ok" (exit 0) or "result: FAILED" (exit 1).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <string.h>  // strdup

#include "alloc_counter.hpp"
#include "nfdi/dnf.h"
#include "replay.hpp"

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

#ifdef NFDI_EIGEN_GUARD
#include <Eigen/Core>
static long g_eigen_asserts = 0;
static const char* g_eigen_last = "";
extern "C" void nfdi_eigen_assert_failed(const char* condition, const char*, int) {
  ++g_eigen_asserts;
  g_eigen_last = condition;
}
#endif

namespace {

using nfdi_test::Replay;

int g_failures = 0;

void check(bool ok, const char* what) {
  std::printf("check %s: %s\n", what, ok ? "ok" : "FAILED");
  if (!ok) ++g_failures;
}

nfdi_dnf* create(const char* dir) {
  char why[1024];
  nfdi_dnf* c = nullptr;
  if (nfdi_dnf_create(dir, &c, why, sizeof why) != NFDI_OK) {
    std::printf("create: FAILED: %s\n", why);
    std::exit(2);
  }
  return c;
}

// x̂, Ŵ and the status, preallocated so that taking one allocates nothing
struct Snapshot {
  explicit Snapshot(const nfdi_dnf* c)
      : x_hat(2 * nfdi_dnf_joints(c)), W(nfdi_dnf_weight_count(c)),
        estimate(2 * nfdi_dnf_joints(c)), predicted(2 * nfdi_dnf_joints(c)) {}
  void take(const nfdi_dnf* c) {
    nfdi_dnf_dnf_state(c, x_hat.data(), x_hat.size());
    nfdi_dnf_weights(c, W.data(), W.size());
    nfdi_dnf_status(c, &status);
    const size_t n = estimate.size() / 2;  // the velocity estimate's q̌̇, ď (if it runs one)
    nfdi_dnf_velocity_estimate(c, estimate.data(), estimate.data() + n, n);
    nfdi_dnf_predicted_state(c, predicted.data(), predicted.size());  // if it runs one
  }
  bool same(const Snapshot& o) const {
    return std::memcmp(x_hat.data(), o.x_hat.data(), x_hat.size() * 8) == 0 &&
           std::memcmp(W.data(), o.W.data(), W.size() * 8) == 0 &&
           std::memcmp(estimate.data(), o.estimate.data(), estimate.size() * 8) == 0 &&
           std::memcmp(predicted.data(), o.predicted.data(), predicted.size() * 8) == 0 &&
           std::memcmp(&status, &o.status, sizeof status) == 0;
  }
  std::vector<double> x_hat, W, estimate, predicted;
  nfdi_dnf_status_info status{};
};

// steps the whole run; torques into u (steps × n); returns the number of failed calls and
// counts in *realigned the steps after which notify_applied moved the DNF state (the
// recorded torque is the Python step's, clipped: it differs from this library's at
// round-off, so nearly every step counts as clipped and realigns)
long run(nfdi_dnf* c, const Replay& r, double* u, long* realigned = nullptr) {
  long failed = 0;
  const size_t two = 2 * r.n, n = r.n;
  nfdi_dnf_status_info status;
  failed += nfdi_dnf_reset(c, r.x(0), two, r.xd(0), two) != NFDI_OK;
  for (long k = 0; k < r.steps; ++k) {
    failed += nfdi_dnf_step(c, k, r.x(k), two, r.xd(k), two, r.xd1(k), two, u + k * n, n) !=
              NFDI_OK;
    failed += nfdi_dnf_notify_applied(c, r.applied(k), n) != NFDI_OK;
    if (realigned && nfdi_dnf_status(c, &status) == NFDI_OK) *realigned += status.realigned;
  }
  return failed;
}

constexpr int kBadCases = 9;
const char* const kBadNames[kBadCases] = {
    "nan in x", "inf in xd_k1", "1e308 in x", "-inf in xd_k", "x too short", "tau too long",
    "x NULL", "applied too short", "reset nan"};
const int kBadExpected[kBadCases] = {NFDI_E_NONFINITE, NFDI_E_NONFINITE, NFDI_E_NONFINITE,
                                     NFDI_E_NONFINITE, NFDI_E_LENGTH,    NFDI_E_LENGTH,
                                     NFDI_E_NULL,      NFDI_E_LENGTH,    NFDI_E_NONFINITE};

// what the refusals returned, kept in preallocated storage and printed after the count
struct BadResults {
  int code[kBadCases];
  bool unchanged[kBadCases];
  char message[kBadCases][600];
};

// the refused calls at step k's inputs; each must return its code and change nothing
void bad_inputs(nfdi_dnf* c, const Replay& r, long k, Snapshot& before, Snapshot& after,
                std::vector<double>& x, std::vector<double>& xd, std::vector<double>& xd1,
                std::vector<double>& tau, BadResults& out) {
  const size_t two = 2 * r.n, n = r.n;
  for (int i = 0; i < kBadCases; ++i) {
    std::memcpy(x.data(), r.x(k), two * 8);
    std::memcpy(xd.data(), r.xd(k), two * 8);
    std::memcpy(xd1.data(), r.xd1(k), two * 8);
    before.take(c);
    int rc;
    double* X = x.data();
    switch (i) {
      case 0: x[1] = NAN; break;
      case 1: xd1[0] = INFINITY; break;
      case 2: x[r.n] = 1e308; break;
      case 3: xd[two - 1] = -INFINITY; break;
      case 6: X = nullptr; break;
      case 8: x[0] = NAN; break;
      default: break;
    }
    if (i == 7) {
      rc = nfdi_dnf_notify_applied(c, tau.data(), n - 1);
    } else if (i == 8) {
      rc = nfdi_dnf_reset(c, x.data(), two, xd.data(), two);
    } else {
      rc = nfdi_dnf_step(c, k, X, i == 4 ? two - 1 : two, xd.data(), two, xd1.data(), two,
                         tau.data(), i == 5 ? n + 1 : n);
    }
    after.take(c);
    out.code[i] = rc;
    out.unchanged[i] = before.same(after);
    std::strncpy(out.message[i], nfdi_dnf_last_error(c), sizeof out.message[i] - 1);
    out.message[i][sizeof out.message[i] - 1] = '\0';
  }
}

// The counter itself: it must see a malloc and an operator new of this program, a malloc
// made inside a shared library (glibc's strdup), and nfdi_dnf_create's allocations (the
// library's code and libpinocchio's). The pointers go through a volatile global so that the
// compiler cannot elide an allocation-free pair (GCC removes a malloc whose result is unused).
void* volatile g_sink = nullptr;

__attribute__((noinline)) void counter_check(const char* dir) {
  nfdi_test::reset_counts();
  nfdi_test::set_counting(true);
  g_sink = std::malloc(24);
  nfdi_test::set_counting(false);
  std::free(g_sink);
  const long direct = nfdi_test::count(nfdi_test::kMalloc);
  nfdi_test::reset_counts();
  nfdi_test::set_counting(true);
  g_sink = new double[3];
  nfdi_test::set_counting(false);
  delete[] static_cast<double*>(g_sink);
  const long news = nfdi_test::count(nfdi_test::kNewArray);
  nfdi_test::reset_counts();
  nfdi_test::set_counting(true);
  g_sink = strdup("a string copied by glibc");
  nfdi_test::set_counting(false);
  std::free(g_sink);
  const long in_libc = nfdi_test::count(nfdi_test::kMalloc);
  nfdi_test::reset_counts();
  nfdi_test::set_counting(true);
  nfdi_dnf* c = create(dir);
  nfdi_test::set_counting(false);
  const long in_create = nfdi_test::total_allocations();
  nfdi_dnf_destroy(c);
  std::printf("counter probes: malloc %ld, new[] %ld, strdup's malloc %ld, "
              "nfdi_dnf_create %ld allocations\n", direct, news, in_libc, in_create);
  check(direct == 1 && news == 1 && in_libc == 1 && in_create > 0,
        "the counter sees a malloc, a new[], a shared library's malloc and create's");
}

void allocation_check(const char* dir, const Replay& r) {
  nfdi_dnf* c = create(dir);
  const size_t n = r.n;
  std::vector<double> u(r.steps * n), x(2 * n), xd(2 * n), xd1(2 * n), tau(n + 1);
  Snapshot before(c), after(c);
  static BadResults bad;
  counter_check(dir);
#ifdef NFDI_EIGEN_GUARD
  Eigen::internal::set_is_malloc_allowed(false);
  { Eigen::VectorXd canary(16); canary.setZero(); }
  Eigen::internal::set_is_malloc_allowed(true);
  check(g_eigen_asserts >= 1, "Eigen's guard sees an allocation");
  g_eigen_asserts = 0;
#endif
  nfdi_test::reset_counts();
  nfdi_test::set_counting(true);
#ifdef NFDI_EIGEN_GUARD
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  long realigned = 0;
  long failed = run(c, r, u.data(), &realigned);
  bad_inputs(c, r, r.steps / 2, before, after, x, xd, xd1, tau, bad);
  failed += run(c, r, u.data(), &realigned);  // reset and run again
#ifdef NFDI_EIGEN_GUARD
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  nfdi_test::set_counting(false);
  long total = nfdi_test::total_allocations();
  std::printf("steps counted: %ld (2 resets, 2 runs of %ld steps with notify_applied, 9 "
              "refused calls); realigned after %ld of them\n", 2 * r.steps, r.steps, realigned);
  for (int kind = 0; kind < nfdi_test::kKinds; ++kind)
    std::printf("count %s: %ld\n", nfdi_test::kAllocKindNames[kind], nfdi_test::count(kind));
  std::printf("allocations: %ld\n", total);
  long wrong = 0;
  for (int i = 0; i < kBadCases; ++i) {
    const bool ok = bad.code[i] == kBadExpected[i] && bad.unchanged[i] && bad.message[i][0];
    wrong += !ok;
    std::printf("bad input %s: code %d (expected %d), state %s: %s\n", kBadNames[i],
                bad.code[i], kBadExpected[i], bad.unchanged[i] ? "unchanged" : "CHANGED",
                bad.message[i]);
  }
  check(failed == 0, "every step of the replay succeeded");
  check(total == 0 && nfdi_test::count(nfdi_test::kFree) == 0 &&
            nfdi_test::count(nfdi_test::kDelete) == 0,
        "no allocation and no free in reset, step, notify_applied and the refusals");
  check(wrong == 0, "bad inputs: their error codes, the state unchanged");
#ifdef NFDI_EIGEN_GUARD
  std::printf("eigen asserts: %ld %s\n", g_eigen_asserts, g_eigen_last);
  check(g_eigen_asserts == 0, "no Eigen allocation or assert under EIGEN_RUNTIME_NO_MALLOC");
#endif
  nfdi_dnf_destroy(c);
}

void thread_check(const char* dir, const Replay& r) {
  const size_t n = r.n, count = r.steps * n;
  std::vector<double> alone(count), first(count), second(count);
  nfdi_dnf *a = create(dir), *b = create(dir), *c = create(dir);
  long failed = run(a, r, alone.data());
  long failed_b = 0, failed_c = 0;
  std::thread tb([&] { failed_b = run(b, r, first.data()); });
  std::thread tc([&] { failed_c = run(c, r, second.data()); });
  tb.join();
  tc.join();
  Snapshot sa(a), sb(b), sc(c);
  sa.take(a);
  sb.take(b);
  sc.take(c);
  double worst = 0.0;
  for (size_t i = 0; i < count; ++i)
    worst = std::fmax(worst, std::fmax(std::fabs(first[i] - alone[i]),
                                       std::fabs(second[i] - alone[i])));
  std::printf("threads: max |u_thread - u_alone| = %.3g over %ld steps\n", worst, r.steps);
  check(failed + failed_b + failed_c == 0, "threads: every step succeeded");
  check(std::memcmp(first.data(), alone.data(), count * 8) == 0 &&
            std::memcmp(second.data(), alone.data(), count * 8) == 0,
        "threads: two instances in two threads give the torques of one alone, bit for bit");
  check(sa.same(sb) && sa.same(sc), "threads: and the same final x_hat, W, p, h");
  nfdi_dnf_destroy(a);
  nfdi_dnf_destroy(b);
  nfdi_dnf_destroy(c);
}

void fp_environment_check(const char* dir, const Replay& r) {
#if defined(__SSE2__)
  nfdi_dnf* c = create(dir);
  std::vector<double> u(r.n);
  const size_t two = 2 * r.n;
  const unsigned before = _mm_getcsr();
  _mm_setcsr(0x1F80);  // the default: all exceptions masked, no FTZ/DAZ, round to nearest
  nfdi_dnf_reset(c, r.x(0), two, r.xd(0), two);
  int rc = nfdi_dnf_step(c, 0, r.x(0), two, r.xd(0), two, r.xd1(0), two, u.data(), r.n);
  const unsigned inside_after = _mm_getcsr();
  _mm_setcsr(before);
  std::printf("mxcsr: caller 0x1f80, after the step 0x%x\n", inside_after);
  check(rc == NFDI_OK && inside_after == 0x1F80, "the caller's MXCSR is restored after a step");
  nfdi_dnf_destroy(c);
#else
  (void)dir;
  (void)r;
  std::printf("mxcsr: not an SSE target\n");
#endif
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DATA_DIR REPLAY_FILE\n", argv[0]);
    return 2;
  }
  Replay r = nfdi_test::read_replay(argv[2]);
#ifdef NFDI_EIGEN_GUARD
  std::printf("build: guarded (EIGEN_RUNTIME_NO_MALLOC, Eigen asserts on)\n");
#else
  std::printf("build: release\n");
#endif
  allocation_check(argv[1], r);
  thread_check(argv[1], r);
  fp_environment_check(argv[1], r);
  std::printf("result: %s\n", g_failures ? "FAILED" : "ok");
  return g_failures ? 1 : 0;
}
