// isect/platform.h — the one header that holds macros and compiler/ISA switches.
//
// Kernels never test ISA macros themselves; they are templates over the SIMD width K and
// the simd/ headers provide vfloat<K> only for the widths the current translation unit was
// compiled for (ISECT_HAS_K4 / K8 / K16).
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(_MSC_VER) && !defined(__clang__)
#define ISECT_INLINE __forceinline
#define ISECT_INLINE_LAMBDA [[msvc::forceinline]]
#else
#define ISECT_INLINE inline __attribute__((always_inline))
/// After a lambda's parameter list: inlined into every call, like ISECT_INLINE functions.
#define ISECT_INLINE_LAMBDA __attribute__((always_inline))
#endif

#if defined(__SSE4_1__)
#define ISECT_HAS_K4 1
#else
#define ISECT_HAS_K4 0
#endif

#if defined(__AVX2__) && defined(__FMA__)
#define ISECT_HAS_K8 1
#else
#define ISECT_HAS_K8 0
#endif

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512DQ__) && defined(__AVX512BW__)
#define ISECT_HAS_K16 1
#else
#define ISECT_HAS_K16 0
#endif

namespace isect {

/// x rounded to float (nearest-even), and kept a float. GCC 12 at -O3 (its SLP vectorizer) was
/// seen to drop the rounding in a double → float → double round trip in scalar code: the float
/// read back as a double kept the double's bits (tests/scalar_o3_test.cpp). The empty asm makes
/// the rounded value opaque to the optimizer, so it is what every later use reads. Scalar set-up
/// code and the K = 1 kernels narrow through this; the SIMD conversions are intrinsics.
ISECT_INLINE float narrow_to_float(double x) {
  float f = static_cast<float>(x);
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  __asm__("" : "+x"(f));
#elif defined(__GNUC__)
  __asm__("" : "+r"(f));
#endif
  return f;
}

/// Widest SIMD width any kernel uses; ray batches are padded to a multiple of it.
inline constexpr int kMaxWidth = 16;
/// Alignment of every SoA array handed to a kernel (one AVX-512 register, one cache line).
inline constexpr std::size_t kAlignment = 64;

}  // namespace isect
