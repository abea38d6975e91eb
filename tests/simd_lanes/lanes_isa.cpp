// The lane operations of one width (sign_bit among them, and the exponent read of sphere.stable's scaling), over a caller's array of floats: compiled once per ISA with
// that ISA's flags (tests/CMakeLists.txt), so simd_lanes_test can compare every width with K = 1.
// The arrays are 64-byte aligned and n a multiple of 16.
#include <cstddef>
#include <cstdint>

#include "isect/quadric/sphere_common.h"
#include "isect/simd/simd.h"

#ifndef LANES_ISA
#error "LANES_ISA must be defined by the build"
#endif

namespace isect::lanes_test {

constexpr int kK = LANES_ISA == 0 ? 1 : LANES_ISA == 1 ? 4 : LANES_ISA == 2 ? 8 : 16;

struct LaneOut {
  float* flush;        ///< flush_subnormal(a[i])
  float* abs_max;      ///< abs_max(a[i], b[i])
  std::uint8_t* finite;  ///< is_finite(a[i])
  float* clamp;          ///< clamp_abs(a[i], |b[i]|)
  float* pow2;           ///< sphere_detail::inv_pow2_floor(|a[i]|)
  std::uint8_t* sign;    ///< sign_bit(a[i])
};

template <int IsaIndex>
void lane_ops(const float* a, const float* b, std::size_t n, const LaneOut& out);

template <>
void lane_ops<LANES_ISA>(const float* a, const float* b, std::size_t n, const LaneOut& out) {
  for (std::size_t i = 0; i + kK <= n; i += kK) {
    const vfloat<kK> x = load<kK>(a + i), y = load<kK>(b + i);
    const vfloat<kK> f = flush_subnormal(x), m = abs_max(x, y), c = clamp_abs(x, abs(y));
    const std::uint32_t fin = movemask(is_finite(x)), sgn = movemask(sign_bit(x));
    const vfloat<kK> p = sphere_detail::inv_pow2_floor<kK>(abs(x));
    for (int l = 0; l < kK; ++l) {
      out.flush[i + l] = extract(f, l);
      out.abs_max[i + l] = extract(m, l);
      out.clamp[i + l] = extract(c, l);
      out.pow2[i + l] = extract(p, l);
      out.finite[i + l] = static_cast<std::uint8_t>((fin >> l) & 1u);
      out.sign[i + l] = static_cast<std::uint8_t>((sgn >> l) & 1u);
    }
  }
}

}  // namespace isect::lanes_test
