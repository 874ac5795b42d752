// Subnormal numbers flushed to zero for the duration of a call (x86 SSE: MXCSR's FTZ and DAZ
// bits), the caller's floating-point environment restored on return: a subnormal
// intermediate (a membership product, a leaked weight) never takes the processor's slow path.
// On other processors nothing changes (their subnormal arithmetic is the caller's setting).
#pragma once

#if defined(__SSE2__) || defined(_M_X64)
#include <xmmintrin.h>
#define NFDI_HAVE_MXCSR 1
#endif

namespace nfdi {

class FlushSubnormals {
 public:
#ifdef NFDI_HAVE_MXCSR
  FlushSubnormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFtzDaz); }
  ~FlushSubnormals() { _mm_setcsr(saved_); }

 private:
  static constexpr unsigned kFtzDaz = 0x8040;  // FTZ (bit 15) | DAZ (bit 6)
  unsigned saved_;
#else
  FlushSubnormals() {}
#endif
  FlushSubnormals(const FlushSubnormals&) = delete;
  FlushSubnormals& operator=(const FlushSubnormals&) = delete;
};

}  // namespace nfdi
