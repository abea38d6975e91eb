// Lane arithmetic of the SIMD layer that the kernels' bit-identity across widths rests on. This
// unit is built for baseline x86-64 (no FMA unit), so fmadd here is the double-precision
// emulation of simd/scalar.h; the wider ISAs are compared against it by the kernel tests.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include "float_bits.h"
#include "isect/simd/simd.h"

namespace {

using isect::test::bits_of;
using isect::test::from_bits;

bool same(float a, float b) { return bits_of(a) == bits_of(b) || (std::isnan(a) && std::isnan(b)); }

TEST(SimdScalar, FmaddIsCorrectlyRoundedOnFrozenHardCases) {
  struct Case {
    float a, b, c;
  };
  // a·b + c lands exactly on a float rounding midpoint after rounding to double (double rounding
  // would go to even the wrong way), in the subnormal range, or cancels catastrophically.
  const Case cases[] = {
      {0x1.000002p+0f, 0x1.000002p+0f, 0x1p-48f},      // 1 + 2^-22 + 2^-46 + 2^-48
      {0x1.000002p+0f, 0x1.fffffcp-1f, -0x1p-24f},     // product just below 1: midpoint after −2^-24
      {0x1.fffffep+0f, 0x1.fffffep+0f, -0x1.fffffcp+1f},
      {0x1p-100f, 0x1p-30f, 0x1p-149f},                // subnormal result
      {0x1.8p-75f, 0x1.8p-75f, -0x1p-149f},
      {0x1.234568p+10f, 0x1.abcdefp-20f, -0x1.e6a5c4p-10f},
      {3.40282347e+38f, 2.0f, -3.40282347e+38f},       // product overflows float, sum does not
      {0x1p+127f, 0x1p+1f, 0.0f},                      // overflow to inf
  };
  for (const Case& k : cases) {
    const float got = isect::fmadd(k.a, k.b, k.c), want = std::fma(k.a, k.b, k.c);
    EXPECT_TRUE(same(got, want)) << std::hexfloat << k.a << " " << k.b << " " << k.c << ": " << got << " vs " << want;
  }
}

TEST(SimdScalar, FmaddMatchesStdFmaOnRandomBits) {
  constexpr std::uint64_t kSeed = 20261212;
  std::mt19937_64 rng(kSeed);
  int mismatches = 0;
  for (int i = 0; i < 2'000'000 && mismatches < 5; ++i) {
    const std::uint64_t r = rng();
    float a = from_bits(static_cast<std::uint32_t>(r)), b = from_bits(static_cast<std::uint32_t>(r >> 32));
    // Keep exponents moderate half the time so that a·b and c overlap and cancel.
    if ((i & 1) && std::isfinite(a) && std::isfinite(b)) {
      int e = 0;
      a = std::ldexp(std::frexp(a, &e), static_cast<int>(rng() % 40) - 20);
      b = std::ldexp(std::frexp(b, &e), static_cast<int>(rng() % 40) - 20);
    }
    float c;
    switch (rng() % 4) {
      case 0: c = from_bits(static_cast<std::uint32_t>(rng())); break;
      case 1: c = -(a * b); break;                                             // cancellation
      case 2: c = from_bits(bits_of(-(a * b)) + static_cast<std::uint32_t>(rng() % 5) - 2); break;
      default: c = std::ldexp(1.0f, static_cast<int>(rng() % 80) - 60); break; // a lone power of two
    }
    const float got = isect::fmadd(a, b, c), want = std::fma(a, b, c);
    if (!same(got, want)) {
      ++mismatches;
      ADD_FAILURE() << "seed " << kSeed << " case " << i << ": fmadd(" << std::hexfloat << a << ", " << b << ", " << c
                    << ") = " << got << ", correctly rounded " << want;
    }
  }
}

TEST(SimdScalar, FmsubAndFnmaddAreFmaddWithSigns) {
  EXPECT_EQ(isect::fmsub(3.0f, 5.0f, 1.0f), 14.0f);
  EXPECT_EQ(isect::fnmadd(3.0f, 5.0f, 1.0f), -14.0f);
  EXPECT_TRUE(same(isect::fmsub(0x1.000002p+0f, 0x1.000002p+0f, -0x1p-48f),
                   std::fma(0x1.000002p+0f, 0x1.000002p+0f, 0x1p-48f)));
}

}  // namespace
