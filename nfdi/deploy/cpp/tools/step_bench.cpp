// Step time of nfdi's C library on a recorded closed-loop run (benchmarks/cpp_step.py runs it
// pinned to one core):
//
//   nfdi_dnf_step_bench DATA_DIR REPLAY_FILE STEPS
//
// STEPS iterations over the recorded run (from its start again, after an untimed reset, when
// it ends). Each iteration times, with steady_clock, in turn:
//   empty  the loop's two clock reads with nothing between (the noise floor),
//   floor  Pinocchio's crba + computeCoriolisMatrix + computeGeneralizedGravity at x(k), called
//          directly (what any controller needing D, C, g pays),
//   step   nfdi_dnf_step at x(k), x_d(k), x_d(k+1);
// then calls nfdi_dnf_notify_applied (untimed) with the step's torque clipped at the effort
// limits the data file records, as the recorded loop clipped (the recorded applied torque
// itself differs from this library's at round-off, which would read as a clip on every
// step). Prints one JSON object: per quantity the median, p99, p99.9, max and mean in µs.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "arm_model.hpp"
#include "data_file.hpp"
#include "nfdi/dnf.h"
#include "replay.hpp"

#if defined(__linux__)
#include <sched.h>
#endif

namespace {

using Clock = std::chrono::steady_clock;

struct Stats {
  double median, p99, p999, max, mean;
};

Stats stats(std::vector<double>& t) {
  std::sort(t.begin(), t.end());
  auto at = [&](double q) { return t[static_cast<size_t>(q * (t.size() - 1))]; };
  double sum = 0.0;
  for (double v : t) sum += v;
  return {at(0.5), at(0.99), at(0.999), t.back(), sum / t.size()};
}

void print(const char* name, const Stats& s, bool last) {
  std::printf("  \"%s\": {\"median_us\": %.4f, \"p99_us\": %.4f, \"p999_us\": %.4f, "
              "\"max_us\": %.4f, \"mean_us\": %.4f}%s\n",
              name, s.median, s.p99, s.p999, s.max, s.mean, last ? "" : ",");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s DATA_DIR REPLAY_FILE STEPS\n", argv[0]);
    return 2;
  }
  const long total = std::atol(argv[3]);
  nfdi_test::Replay r = nfdi_test::read_replay(argv[2]);
  char why[1024];
  nfdi_dnf* c = nullptr;
  if (nfdi_dnf_create(argv[1], &c, why, sizeof why) != NFDI_OK) {
    std::fprintf(stderr, "%s\n", why);
    return 2;
  }
  nfdi::DnfData data = nfdi::read_data_directory(argv[1]);
  nfdi::ArmModel arm(data.urdf_xml, data.locked);
  const size_t n = r.n, two = 2 * n;
  std::vector<double> empty(total), floor(total), step(total), u(n), applied(n), limit(n);
  nfdi_dnf_effort_limit(c, limit.data(), n);
  long clipped = 0;
  long failed = 0;
  for (long i = 0; i < total; ++i) {
    const long k = i % r.steps;
    if (k == 0) failed += nfdi_dnf_reset(c, r.x(0), two, r.xd(0), two) != NFDI_OK;
    auto t0 = Clock::now();
    auto t1 = Clock::now();
    arm.raw_terms(r.x(k), r.x(k) + n);
    auto t2 = Clock::now();
    auto t3 = Clock::now();
    failed += nfdi_dnf_step(c, k, r.x(k), two, r.xd(k), two, r.xd1(k), two, u.data(), n) !=
              NFDI_OK;
    auto t4 = Clock::now();
    bool clip = false;
    for (size_t a = 0; a < n; ++a) {
      applied[a] = std::min(std::max(u[a], -limit[a]), limit[a]);
      clip = clip || applied[a] != u[a];
    }
    clipped += clip;
    nfdi_dnf_notify_applied(c, applied.data(), n);
    empty[i] = std::chrono::duration<double, std::micro>(t1 - t0).count();
    floor[i] = std::chrono::duration<double, std::micro>(t2 - t1).count();
    step[i] = std::chrono::duration<double, std::micro>(t4 - t3).count();
  }
  int cpu = -1;
#if defined(__linux__)
  cpu = sched_getcpu();
#endif
  Stats se = stats(empty), sf = stats(floor), ss = stats(step);
  std::printf("{\n  \"samples\": %ld,\n  \"replay_steps\": %ld,\n  \"n\": %d,\n  \"cpu\": %d,\n"
              "  \"failed_steps\": %ld,\n  \"clipped_steps\": %ld,\n",
              total, r.steps, r.n, cpu, failed, clipped);
  print("empty", se, false);
  print("floor", sf, false);
  print("step", ss, false);
  std::printf("  \"step_over_floor_median\": %.4f,\n  \"step_over_floor_p99\": %.4f\n}\n",
              ss.median / sf.median, ss.p99 / sf.p99);
  nfdi_dnf_destroy(c);
  return failed ? 1 : 0;
}
