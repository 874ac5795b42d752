// Forced into the guarded test build (-include): Eigen's asserts report to the test instead
// of aborting, so that EIGEN_RUNTIME_NO_MALLOC's "heap allocation is forbidden" is counted.
#pragma once

extern "C" void nfdi_eigen_assert_failed(const char* condition, const char* file, int line);

#define eigen_assert(x)                                                \
  do {                                                                 \
    if (!static_cast<bool>(x)) nfdi_eigen_assert_failed(#x, __FILE__, __LINE__); \
  } while (false)
