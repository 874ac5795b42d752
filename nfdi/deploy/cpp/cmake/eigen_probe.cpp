// Prints the Eigen configuration a translation unit is compiled with (the macros that decide
// the alignment and the vectorization of Eigen's types, hence the layout of Pinocchio's
// Model and Data). cmake/EigenConfig.cmake compiles it twice and compares.
#include <Eigen/Core>
#include <cstdio>

int main() {
  std::printf("EIGEN_MAX_ALIGN_BYTES=%d\n", int(EIGEN_MAX_ALIGN_BYTES));
  std::printf("EIGEN_MAX_STATIC_ALIGN_BYTES=%d\n", int(EIGEN_MAX_STATIC_ALIGN_BYTES));
#ifdef EIGEN_VECTORIZE
  std::printf("EIGEN_VECTORIZE=1\n");
#else
  std::printf("EIGEN_VECTORIZE=0\n");
#endif
#ifdef EIGEN_VECTORIZE_SSE2
  std::printf("EIGEN_VECTORIZE_SSE2=1\n");
#else
  std::printf("EIGEN_VECTORIZE_SSE2=0\n");
#endif
#ifdef EIGEN_VECTORIZE_SSE3
  std::printf("EIGEN_VECTORIZE_SSE3=1\n");
#else
  std::printf("EIGEN_VECTORIZE_SSE3=0\n");
#endif
#ifdef EIGEN_VECTORIZE_SSSE3
  std::printf("EIGEN_VECTORIZE_SSSE3=1\n");
#else
  std::printf("EIGEN_VECTORIZE_SSSE3=0\n");
#endif
#ifdef EIGEN_VECTORIZE_SSE4_1
  std::printf("EIGEN_VECTORIZE_SSE4_1=1\n");
#else
  std::printf("EIGEN_VECTORIZE_SSE4_1=0\n");
#endif
#ifdef EIGEN_VECTORIZE_SSE4_2
  std::printf("EIGEN_VECTORIZE_SSE4_2=1\n");
#else
  std::printf("EIGEN_VECTORIZE_SSE4_2=0\n");
#endif
#ifdef EIGEN_VECTORIZE_AVX
  std::printf("EIGEN_VECTORIZE_AVX=1\n");
#else
  std::printf("EIGEN_VECTORIZE_AVX=0\n");
#endif
#ifdef EIGEN_VECTORIZE_AVX2
  std::printf("EIGEN_VECTORIZE_AVX2=1\n");
#else
  std::printf("EIGEN_VECTORIZE_AVX2=0\n");
#endif
#ifdef EIGEN_VECTORIZE_FMA
  std::printf("EIGEN_VECTORIZE_FMA=1\n");
#else
  std::printf("EIGEN_VECTORIZE_FMA=0\n");
#endif
#ifdef EIGEN_VECTORIZE_AVX512
  std::printf("EIGEN_VECTORIZE_AVX512=1\n");
#else
  std::printf("EIGEN_VECTORIZE_AVX512=0\n");
#endif
#ifdef EIGEN_VECTORIZE_NEON
  std::printf("EIGEN_VECTORIZE_NEON=1\n");
#else
  std::printf("EIGEN_VECTORIZE_NEON=0\n");
#endif
#ifdef EIGEN_DONT_ALIGN
  std::printf("EIGEN_DONT_ALIGN=1\n");
#else
  std::printf("EIGEN_DONT_ALIGN=0\n");
#endif
#ifdef EIGEN_DONT_VECTORIZE
  std::printf("EIGEN_DONT_VECTORIZE=1\n");
#else
  std::printf("EIGEN_DONT_VECTORIZE=0\n");
#endif
  return 0;
}
