// isect/embree/ftz.h — optional flush-to-zero / denormals-are-zero for the calling thread.
//
// Embree's manual recommends setting FTZ and DAZ in MXCSR for speed. The oracle does not: MXCSR is
// per thread and belongs to the caller, and the library's semantics (ray.h) already read subnormal
// direction components as zero without DAZ. A caller that wants Embree's recommended mode (for
// timing, or to see what changes) opens a ScopedFtzDaz around the trace; docs/embree.md says what
// differs with subnormal inputs.
#pragma once

#include <xmmintrin.h>

namespace isect::embree {

/// MXCSR bit 15: results that would be subnormal become zero.
inline constexpr unsigned kMxcsrFtz = 1u << 15;
/// MXCSR bit 6: subnormal operands are read as zero.
inline constexpr unsigned kMxcsrDaz = 1u << 6;

/// Sets FTZ and DAZ for the calling thread and restores the previous MXCSR when destroyed.
class ScopedFtzDaz {
 public:
  ScopedFtzDaz() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kMxcsrFtz | kMxcsrDaz); }
  ~ScopedFtzDaz() { _mm_setcsr(saved_); }
  ScopedFtzDaz(const ScopedFtzDaz&) = delete;
  ScopedFtzDaz& operator=(const ScopedFtzDaz&) = delete;

  /// The MXCSR value in force before this scope.
  unsigned saved() const { return saved_; }

 private:
  unsigned saved_;
};

/// True when both FTZ and DAZ are set for the calling thread.
inline bool ftz_daz_enabled() {
  const unsigned m = _mm_getcsr();
  return (m & kMxcsrFtz) && (m & kMxcsrDaz);
}

}  // namespace isect::embree
