// nfdi_dnf_mujoco_loop: nfdi's DNF controller (the C library, include/nfdi/dnf.h) closing a
// fixed-rate loop around an arm simulated by MuJoCo's C API — no Python.
//
//   nfdi_dnf_mujoco_loop LOOP_CFG [--free] [--duration S] [--trace FILE]
//
// LOOP_CFG is the loop file `nfdi deploy` writes (example/loop.cfg; docs/src/real-arm.md):
// the MuJoCo model (nfdi's MuJoCo conversion of the arm), the controller's data directory, the
// task reference sampled at the control instants, the initial state, δ, the plant step, the
// soft start's T_s, the actuators' clip and the measurement latency L. Every period k (t_k = k δ):
//   1. measure y(k) = [q; q̇] from MuJoCo; with L = d δ + j h > 0 (h the plant step) the
//      controller is handed the measurement of the state at t_k − L, taken at the end of the
//      plant step that reaches it, and y(0) while t_k < L (as nfdi's Python loop does);
//   2. x_r(k), x_r(k+1): the task reference blended from the measured y(0) over T_s
//      (nfdi_soft_start_blend, include/nfdi/soft_start.h);
//   3. u_c = nfdi_dnf_step(...), timed; u = clip(u_c) at the effort limits;
//      nfdi_dnf_notify_applied(u);
//   4. hold u (qfrc_applied) over δ / h MuJoCo steps;
//   5. unless --free, sleep until t_{k+1} on CLOCK_MONOTONIC (absolute deadlines).
// It prints the tracking error per joint (against the task reference) and the distribution of
// the step's time; --trace writes t, q, u of every period as CSV.
#include <mujoco/mujoco.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "nfdi/dnf.h"
#include "nfdi/soft_start.h"

namespace {

[[noreturn]] void fail(const std::string& why) {
  std::fprintf(stderr, "nfdi_dnf_mujoco_loop: %s\n", why.c_str());
  std::exit(1);
}

struct LoopConfig {
  std::string model, data, reference;
  std::vector<std::string> joints;
  double delta = 0, plant_step = 0, soft_start = 0, latency = 0;
  std::vector<double> x0, effort_limit;
};

std::string folder_of(const std::string& path) {
  size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string relative_to(const std::string& folder, const std::string& path) {
  return !path.empty() && path[0] == '/' ? path : folder + "/" + path;
}

std::vector<double> numbers(std::istringstream& rest, const std::string& key, size_t want) {
  std::vector<double> out;
  std::string word;
  while (rest >> word) {
    char* end = nullptr;
    double v = std::strtod(word.c_str(), &end);  // "inf" reads as +inf
    if (end == word.c_str() || *end != '\0') fail("loop file: " + key + ": not a number: " + word);
    out.push_back(v);
  }
  if (want && out.size() != want)
    fail("loop file: " + key + " has " + std::to_string(out.size()) + " values, expected " +
         std::to_string(want));
  return out;
}

LoopConfig read_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail("cannot read the loop file " + path);
  LoopConfig cfg;
  std::string folder = folder_of(path), line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "model" || key == "data" || key == "reference") {
      std::string value;
      words >> value;
      (key == "model" ? cfg.model : key == "data" ? cfg.data : cfg.reference) =
          relative_to(folder, value);
    } else if (key == "joints") {
      std::string name;
      while (words >> name) cfg.joints.push_back(name);
    } else if (key == "delta" || key == "plant_step" || key == "soft_start" ||
               key == "latency") {
      double v = numbers(words, key, 1)[0];
      (key == "delta" ? cfg.delta : key == "plant_step" ? cfg.plant_step
                    : key == "soft_start" ? cfg.soft_start : cfg.latency) = v;
    } else if (key == "x0") {
      cfg.x0 = numbers(words, key, 0);
    } else if (key == "effort_limit") {
      cfg.effort_limit = numbers(words, key, 0);
    } else {
      fail("loop file " + path + ": unknown key '" + key + "'");
    }
  }
  size_t n = cfg.joints.size();
  if (n == 0 || cfg.model.empty() || cfg.data.empty() || cfg.reference.empty())
    fail("loop file " + path + " needs model, data, reference and joints");
  if (cfg.x0.size() != 2 * n || cfg.effort_limit.size() != n)
    fail("loop file " + path + ": x0 needs 2n and effort_limit n values (n = " +
         std::to_string(n) + ")");
  if (!(cfg.delta > 0) || !(cfg.plant_step > 0) || !(cfg.soft_start >= 0) ||
      !(cfg.latency >= 0))
    fail("loop file " + path + ": delta and plant_step must be > 0, soft_start and latency >= 0");
  if (std::fabs(cfg.latency / cfg.plant_step - std::round(cfg.latency / cfg.plant_step)) > 1e-9)
    fail("loop file " + path + ": latency is not a multiple of plant_step");
  return cfg;
}

// Rows t, q_1..q_n, q̇_1..q̇_n at t_k = k δ, k = 0..K.
std::vector<std::vector<double>> read_reference(const std::string& path, size_t n) {
  std::ifstream in(path);
  if (!in) fail("cannot read the reference " + path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;  // comments, header
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream words(line);
    rows.push_back(numbers(words, "reference row " + std::to_string(rows.size()), 2 * n + 1));
  }
  if (rows.size() < 2) fail("the reference " + path + " has fewer than two rows");
  return rows;
}

double now_seconds() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void sleep_until(double t) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t);
  ts.tv_nsec = static_cast<long>((t - ts.tv_sec) * 1e9);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

double quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  size_t i = static_cast<size_t>(std::ceil(p * v.size())) ;
  return v[std::min(v.size() - 1, i == 0 ? 0 : i - 1)];
}

struct Arm {  // the MuJoCo model and the addresses of the controlled joints
  mjModel* m;
  mjData* d;
  std::vector<int> qadr, dof;
};

Arm load_arm(const LoopConfig& cfg) {
  char error[1000] = "";
  Arm arm{mj_loadXML(cfg.model.c_str(), nullptr, error, sizeof error), nullptr, {}, {}};
  if (!arm.m) fail("MuJoCo cannot load " + cfg.model + ": " + error);
  if (std::fabs(cfg.delta / cfg.plant_step - std::round(cfg.delta / cfg.plant_step)) > 1e-9)
    fail("delta is not a multiple of plant_step");
  arm.m->opt.timestep = cfg.plant_step;
  arm.d = mj_makeData(arm.m);
  for (const std::string& name : cfg.joints) {
    int id = mj_name2id(arm.m, mjOBJ_JOINT, name.c_str());
    if (id < 0) fail("the MuJoCo model " + cfg.model + " has no joint '" + name + "'");
    arm.qadr.push_back(arm.m->jnt_qposadr[id]);
    arm.dof.push_back(arm.m->jnt_dofadr[id]);
  }
  if (static_cast<size_t>(arm.m->nv) != cfg.joints.size())
    fail("the MuJoCo model has " + std::to_string(arm.m->nv) + " degrees of freedom, the loop "
         "file names " + std::to_string(cfg.joints.size()) + " joints");
  return arm;
}

struct Options {
  std::string config, trace;
  bool paced = true;
  double duration = -1;
};

Options parse_arguments(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--free") o.paced = false;
    else if (a == "--trace" && i + 1 < argc) o.trace = argv[++i];
    else if (a == "--duration" && i + 1 < argc) o.duration = std::atof(argv[++i]);
    else if (!a.empty() && a[0] != '-' && o.config.empty()) o.config = a;
    else fail("usage: nfdi_dnf_mujoco_loop LOOP_CFG [--free] [--duration S] [--trace FILE]");
  }
  if (o.config.empty())
    fail("usage: nfdi_dnf_mujoco_loop LOOP_CFG [--free] [--duration S] [--trace FILE]");
  return o;
}

void print_report(const std::vector<std::string>& joints, const std::vector<double>& max_err,
                  const std::vector<double>& max_err_after, const std::vector<double>& sq_err,
                  long periods, const std::vector<double>& step_us, double period_us,
                  long missed, bool paced, long clipped) {
  std::printf("tracking error |q - q_d| per joint [rad] (%ld periods):\n", periods);
  std::printf("  %-24s %12s %14s %12s\n", "joint", "max", "max after T_s", "rms");
  for (size_t l = 0; l < joints.size(); ++l)
    std::printf("  %-24s %12.4e %14.4e %12.4e\n", joints[l].c_str(), max_err[l],
                max_err_after[l], std::sqrt(sq_err[l] / periods));
  std::printf("nfdi_dnf_step time [us]: median %.2f  p90 %.2f  p99 %.2f  p99.9 %.2f  max %.2f\n",
              quantile(step_us, 0.5), quantile(step_us, 0.9), quantile(step_us, 0.99),
              quantile(step_us, 0.999), *std::max_element(step_us.begin(), step_us.end()));
  std::printf("clipped steps: %ld of %ld\n", clipped, periods);
  if (paced)
    std::printf("period %.0f us: %ld deadlines missed\n", period_us, missed);
  else
    std::printf("free-running (--free): no pacing\n");
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse_arguments(argc, argv);
  const LoopConfig cfg = read_config(opt.config);
  const size_t n = cfg.joints.size();
  const auto ref = read_reference(cfg.reference, n);
  Arm arm = load_arm(cfg);

  char why[1024];
  nfdi_dnf* c = nullptr;
  if (nfdi_dnf_create(cfg.data.c_str(), &c, why, sizeof why) != NFDI_OK) fail(why);
  if (static_cast<size_t>(nfdi_dnf_joints(c)) != n) fail("the data directory's arm has another n");
  if (std::fabs(nfdi_dnf_period(c) - cfg.delta) > 1e-12 * cfg.delta)
    fail("the controller's δ differs from the loop file's delta");

  const int substeps = static_cast<int>(std::lround(cfg.delta / cfg.plant_step));
  long K = static_cast<long>(ref.size()) - 1;
  if (opt.duration >= 0) K = std::min(K, static_cast<long>(std::lround(opt.duration / cfg.delta)));

  // x(0) into MuJoCo; y(0) is the measurement of it; the reference blend starts there
  mj_resetData(arm.m, arm.d);
  for (size_t l = 0; l < n; ++l) {
    arm.d->qpos[arm.qadr[l]] = cfg.x0[l];
    arm.d->qvel[arm.dof[l]] = cfg.x0[n + l];
  }
  std::vector<double> y(2 * n), y0(2 * n), xd0(ref[0].begin() + 1, ref[0].end());
  std::vector<double> xr_k(2 * n), xr_k1(2 * n), tau(n), u(n);
  auto measure = [&] {
    for (size_t l = 0; l < n; ++l) {
      y[l] = arm.d->qpos[arm.qadr[l]];
      y[n + l] = arm.d->qvel[arm.dof[l]];
    }
  };
  measure();
  y0 = y;
  // the measurement latency L = d δ + j h: the measurements of t_k − L .. t_k in a ring of
  // d + 1; inside a period, the sample j plant steps before its end
  const long lag = std::lround(cfg.latency / cfg.plant_step);
  const long d_lag = lag / substeps, j_lag = lag % substeps;
  std::vector<std::vector<double>> seen_ring(d_lag + 1, y0);
  if (nfdi_dnf_reset(c, y0.data(), 2 * n, cfg.soft_start > 0 ? y0.data() : xd0.data(), 2 * n) !=
      NFDI_OK)
    fail(nfdi_dnf_last_error(c));

  std::FILE* trace = opt.trace.empty() ? nullptr : std::fopen(opt.trace.c_str(), "w");
  if (!opt.trace.empty() && !trace) fail("cannot write " + opt.trace);
  auto write_trace = [&](long k, const std::vector<double>* torque) {
    if (!trace) return;
    std::fprintf(trace, "%.17g", k * cfg.delta);
    for (size_t l = 0; l < n; ++l) std::fprintf(trace, ",%.17g", arm.d->qpos[arm.qadr[l]]);
    for (size_t l = 0; l < n; ++l) std::fprintf(trace, ",%.17g", torque ? (*torque)[l] : 0.0);
    std::fprintf(trace, "\n");
  };

  std::vector<double> step_us(K), max_err(n, 0.0), max_after(n, 0.0), sq_err(n, 0.0);
  long missed = 0, clipped = 0;
  const double start = now_seconds();
  for (long k = 0; k < K; ++k) {
    if (k > 0 && j_lag == 0) measure();  // with j > 0, y was sampled inside the last period
    seen_ring[k % (d_lag + 1)] = y;
    const std::vector<double>& seen = seen_ring[(k < d_lag ? 0 : k - d_lag) % (d_lag + 1)];
    const double t_k = k * cfg.delta, t_k1 = (k + 1) * cfg.delta;
    std::copy(ref[k].begin() + 1, ref[k].end(), xr_k.begin());
    std::copy(ref[k + 1].begin() + 1, ref[k + 1].end(), xr_k1.begin());
    if (cfg.soft_start > 0 && t_k < cfg.soft_start) {
      nfdi_soft_start_blend(cfg.soft_start, y0.data(), xd0.data(), 2 * n, t_k, xr_k.data());
      nfdi_soft_start_blend(cfg.soft_start, y0.data(), xd0.data(), 2 * n, t_k1, xr_k1.data());
    }
    const double t0 = now_seconds();
    int code = nfdi_dnf_step(c, k, seen.data(), 2 * n, xr_k.data(), 2 * n, xr_k1.data(), 2 * n,
                             tau.data(), n);
    step_us[k] = 1e6 * (now_seconds() - t0);
    if (code != NFDI_OK) fail(nfdi_dnf_last_error(c));
    bool clip = false;
    for (size_t l = 0; l < n; ++l) {
      const double lim = cfg.effort_limit[l];
      u[l] = std::fmin(std::fmax(tau[l], -lim), lim);
      clip = clip || u[l] != tau[l];
    }
    clipped += clip;
    if (nfdi_dnf_notify_applied(c, u.data(), n) != NFDI_OK) fail(nfdi_dnf_last_error(c));
    write_trace(k, &u);
    for (size_t l = 0; l < n; ++l) arm.d->qfrc_applied[arm.dof[l]] = u[l];
    for (int s = 0; s < substeps; ++s) {
      mj_step(arm.m, arm.d);
      if (j_lag > 0 && s + 1 == substeps - j_lag) measure();  // x(t_k+1 − j h)
    }
    for (size_t l = 0; l < n; ++l) {  // x(k+1) against the task reference q_d(t_{k+1})
      const double e = std::fabs(arm.d->qpos[arm.qadr[l]] - ref[k + 1][1 + l]);
      max_err[l] = std::max(max_err[l], e);
      if (t_k1 >= cfg.soft_start) max_after[l] = std::max(max_after[l], e);
      sq_err[l] += e * e;
      if (!std::isfinite(e)) fail("the loop diverged at step " + std::to_string(k));
    }
    if (opt.paced) {
      const double deadline = start + t_k1;
      if (now_seconds() > deadline) ++missed;
      else sleep_until(deadline);
    }
  }
  write_trace(K, nullptr);
  if (trace) std::fclose(trace);
  print_report(cfg.joints, max_err, max_after, sq_err, K, step_us, 1e6 * cfg.delta, missed,
               opt.paced, clipped);
  nfdi_dnf_destroy(c);
  mj_deleteData(arm.d);
  mj_deleteModel(arm.m);
  return 0;
}
