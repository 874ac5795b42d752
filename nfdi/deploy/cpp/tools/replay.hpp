// A recorded closed-loop run, as nfdi.deploy.replay writes it: the magic "NFDIRPL1", int64 n,
// int64 steps, then per step the float64 rows x(k) (2n), x_d(k) (2n), x_d(k+1) (2n) and the
// torque applied over the period (n), little-endian.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace nfdi_test {

struct Replay {
  int n = 0;
  long steps = 0;
  std::vector<double> data;  // steps × 7n
  const double* x(long k) const { return data.data() + k * 7 * n; }
  const double* xd(long k) const { return x(k) + 2 * n; }
  const double* xd1(long k) const { return x(k) + 4 * n; }
  const double* applied(long k) const { return x(k) + 6 * n; }
};

inline Replay read_replay(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot open the replay file " + path);
  char magic[8];
  int64_t n = 0, steps = 0;
  bool ok = std::fread(magic, 1, 8, f) == 8 && std::memcmp(magic, "NFDIRPL1", 8) == 0 &&
            std::fread(&n, 8, 1, f) == 1 && std::fread(&steps, 8, 1, f) == 1 && n > 0 &&
            steps > 0;
  Replay r;
  if (ok) {
    r.n = static_cast<int>(n);
    r.steps = static_cast<long>(steps);
    r.data.resize(static_cast<size_t>(steps) * 7 * n);
    ok = std::fread(r.data.data(), 8, r.data.size(), f) == r.data.size();
  }
  std::fclose(f);
  if (!ok) throw std::runtime_error(path + " is not a replay file (NFDIRPL1)");
  return r;
}

}  // namespace nfdi_test
