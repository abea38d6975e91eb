// Lane operations whose wide forms are not the scalar formula written lane-wise (at K = 16
// flush_subnormal is a bit operation, abs_max and clamp_abs are VRANGEPS; is_finite and sign_bit beside them;
// sphere.stable's exponent read inv_pow2_floor, integer operations on the bits at every width):
// every width against K = 1 and K = 1 against the plain definition, on every class of float (zeros,
// subnormals on both sides of 2^-126, normals, ±inf, NaN) and on random bit patterns, with and
// without FTZ/DAZ. Widths this CPU lacks skip visibly.
#include <gtest/gtest.h>

#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "isect/aligned.h"
#include "isect/dispatch.h"
#include "float_bits.h"
#include "isect/simd/simd.h"

namespace isect::lanes_test {

struct LaneOut {
  float* flush;
  float* abs_max;
  std::uint8_t* finite;
  float* clamp;
  float* pow2;
  std::uint8_t* sign;
};
template <int IsaIndex>
void lane_ops(const float* a, const float* b, std::size_t n, const LaneOut& out);
template <>
void lane_ops<0>(const float*, const float*, std::size_t, const LaneOut&);
template <>
void lane_ops<1>(const float*, const float*, std::size_t, const LaneOut&);
template <>
void lane_ops<2>(const float*, const float*, std::size_t, const LaneOut&);
template <>
void lane_ops<3>(const float*, const float*, std::size_t, const LaneOut&);

namespace {

constexpr std::uint64_t kSeed = 0x5eed51d0u;

using isect::test::bits_of;
using isect::test::from_bits;

// Special values first, then random bit patterns (every exponent, both signs).
std::vector<float> inputs() {
  std::vector<float> v = {0.0f,           -0.0f,         0x1p-149f,       -0x1p-149f,     0x1.fffffcp-127f,
                          -0x1.fffffcp-127f, 0x1p-126f,    -0x1p-126f,      0x1.000002p-126f, 1.0f,
                          -1.0f,          3.5f,          0x1.fffffep127f, -0x1.fffffep127f, HUGE_VALF,
                          -HUGE_VALF,     NAN,           -NAN};
  std::mt19937_64 rng(kSeed);
  while (v.size() < 4096) v.push_back(from_bits(static_cast<std::uint32_t>(rng())));
  return v;
}

struct Expected {
  float flush, abs_max, clamp, pow2;
  bool finite, sign;
};

// sphere_detail::inv_pow2_floor(x) for x = |a| by its definition: 2^-e, e = ilogb(x) clamped to
// [−126, 126], with zeros and subnormals at −126 and inf and NaN at 126.
float inv_pow2_reference(float x) {
  int e = 126;
  if (std::isfinite(x)) e = x < 0x1p-126f ? -126 : std::min(std::max(std::ilogb(x), -126), 126);
  return std::ldexp(1.0f, -e);
}
Expected scalar_reference(float a, float b) {
  const float m = std::fabs(b);
  return {std::fabs(a) < 0x1p-126f ? std::copysign(0.0f, a) : a, std::fmax(std::fabs(a), std::fabs(b)),
          a > m ? m : a < -m ? -m : a, inv_pow2_reference(std::fabs(a)), std::isfinite(a),
          (bits_of(a) >> 31) != 0};
}

struct Outputs {
  AlignedVector<float> flush, abs_max;
  std::vector<std::uint8_t> finite;
  AlignedVector<float> clamp, pow2;
  std::vector<std::uint8_t> sign;
};

Outputs run_width(Isa isa, const AlignedVector<float>& a, const AlignedVector<float>& b, bool ftz) {
  const std::size_t n = a.size();
  Outputs o{AlignedVector<float>(n), AlignedVector<float>(n), std::vector<std::uint8_t>(n), AlignedVector<float>(n),
            AlignedVector<float>(n), std::vector<std::uint8_t>(n)};
  const LaneOut out{o.flush.data(), o.abs_max.data(), o.finite.data(), o.clamp.data(), o.pow2.data(), o.sign.data()};
  const unsigned saved = _mm_getcsr();
  if (ftz) _mm_setcsr(saved | 0x8040u);  // FTZ (bit 15) and DAZ (bit 6)
  switch (isa) {
    case Isa::kScalar: lane_ops<0>(a.data(), b.data(), n, out); break;
    case Isa::kSse4: lane_ops<1>(a.data(), b.data(), n, out); break;
    case Isa::kAvx2: lane_ops<2>(a.data(), b.data(), n, out); break;
    case Isa::kAvx512: lane_ops<3>(a.data(), b.data(), n, out); break;
  }
  _mm_setcsr(saved);
  return o;
}

// Every width gives the bits of K = 1 in the same FTZ/DAZ mode, and K = 1 without FTZ/DAZ is the
// definition (with FTZ/DAZ abs_max of subnormals reads them as zeros, at every width alike).
void check_width(Isa isa, bool ftz) {
  const std::vector<float> in = inputs();
  const std::size_t n = in.size();
  AlignedVector<float> a(in.begin(), in.end()), b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = in[(i * 7 + 3) % n];
  const Outputs ref = run_width(Isa::kScalar, a, b, ftz);
  const Outputs got = run_width(isa, a, b, ftz);
  for (std::size_t i = 0; i < n; ++i) {
    SCOPED_TRACE(testing::Message() << isa_name(isa) << (ftz ? " FTZ/DAZ" : "") << " seed " << kSeed << " index " << i
                                    << std::hexfloat << " a = " << a[i] << " b = " << b[i]);
    const Expected e = scalar_reference(a[i], b[i]);
    EXPECT_EQ(bits_of(ref.flush[i]), bits_of(e.flush)) << "flush_subnormal, K = 1";  // NaN comes back as it is
    EXPECT_EQ(bits_of(got.flush[i]), bits_of(ref.flush[i])) << "flush_subnormal";
    EXPECT_EQ(ref.finite[i] != 0, e.finite) << "is_finite, K = 1";
    EXPECT_EQ(got.finite[i], ref.finite[i]) << "is_finite";
    // The sign bit, −0 and NaN included (a bit operation: the same under FTZ/DAZ).
    EXPECT_EQ(ref.sign[i] != 0, e.sign) << "sign_bit, K = 1";
    EXPECT_EQ(got.sign[i], ref.sign[i]) << "sign_bit";
    // The exponent read is an integer operation: the same bits with and without FTZ/DAZ.
    EXPECT_EQ(bits_of(ref.pow2[i]), bits_of(e.pow2)) << "inv_pow2_floor, K = 1";
    EXPECT_EQ(bits_of(got.pow2[i]), bits_of(ref.pow2[i])) << "inv_pow2_floor";
    // abs_max, clamp_abs: callers pass no NaN (scalar.h); their values for NaN inputs are unspecified.
    if (std::isnan(a[i]) || std::isnan(b[i])) continue;
    if (!ftz) {
      EXPECT_EQ(bits_of(ref.abs_max[i]), bits_of(e.abs_max)) << "abs_max, K = 1";
      if (std::fabs(b[i]) >= 0x1p-126f) EXPECT_EQ(bits_of(ref.clamp[i]), bits_of(e.clamp)) << "clamp_abs, K = 1";
    }
    EXPECT_EQ(bits_of(got.abs_max[i]), bits_of(ref.abs_max[i])) << "abs_max";
    // clamp_abs takes a normal or infinite m (for m = 0, or a subnormal m under DAZ, the sign of
    // a zero result is unspecified).
    if (std::fabs(b[i]) >= 0x1p-126f) EXPECT_EQ(bits_of(got.clamp[i]), bits_of(ref.clamp[i])) << "clamp_abs";
  }
}

class SimdLanes : public testing::TestWithParam<Isa> {};

TEST_P(SimdLanes, MatchTheScalarDefinition) {
  if (!isa_supported(GetParam())) GTEST_SKIP() << isa_name(GetParam()) << " is not supported by this CPU";
  check_width(GetParam(), false);
}

TEST_P(SimdLanes, MatchTheScalarDefinitionUnderFtzDaz) {
  if (!isa_supported(GetParam())) GTEST_SKIP() << isa_name(GetParam()) << " is not supported by this CPU";
  check_width(GetParam(), true);
}

INSTANTIATE_TEST_SUITE_P(EveryWidth, SimdLanes, testing::ValuesIn(kAllIsas),
                         [](const testing::TestParamInfo<Isa>& i) { return std::string(isa_name(i.param)); });

}  // namespace
}  // namespace isect::lanes_test
