// Private to isect_raygen: the counter-based draw of the triangle, quad and mesh generators.
//
// The same construction as the box generator in raygen.cpp (value n of a case is the SplitMix64
// finalizer of key + n·γ, the key coming from isect::gen::hash), so that the triangle family draws
// the way the box family does. Double-precision helpers spell out every sum in a fixed order;
// with contraction off they give the same bits on every build.
#pragma once

#include <glm/vec3.hpp>

#include <cmath>
#include <cstdint>

namespace isect::gen::detail {

inline std::uint64_t mix64(std::uint64_t z) {
  // SplitMix64 finalizer (Steele, Lea, Flood: "Fast splittable pseudorandom number generators", 2014).
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// Draws key-derived values in counter order: value n is mix64(key + n·γ). Local to one case.
class Rng {
 public:
  explicit Rng(std::uint64_t key) : key_(key) {}
  std::uint64_t next() { return mix64(key_ + (++n_) * 0x9e3779b97f4a7c15ull); }
  /// Integer in [0, n).
  int below(int n) { return static_cast<int>((next() >> 11) % static_cast<std::uint64_t>(n)); }
  bool coin() { return next() >> 63; }
  bool one_in(int n) { return below(n) == 0; }
  /// Double in [0, 1) with 53 random bits.
  double unit() { return static_cast<double>(next() >> 11) * 0x1p-53; }
  double uniform(double a, double b) { return a + (b - a) * unit(); }
  double sign() { return coin() ? 1.0 : -1.0; }
  /// Log-uniform-ish in [2^lo, 2^hi): a uniform significand, then a uniform octave.
  double octaves(int lo, int hi) {
    const double m = 1.0 + unit();
    return std::ldexp(m, lo + below(hi - lo));
  }
  /// Non-zero integer in [-n, n].
  double small_int(int n) {
    const int k = 1 + below(n);
    return coin() ? k : -k;
  }

 private:
  std::uint64_t key_;
  std::uint64_t n_ = 0;
};

using DVec = glm::dvec3;

inline double dot(const DVec& a, const DVec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline DVec cross(const DVec& a, const DVec& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const DVec& v) { return std::sqrt(dot(v, v)); }

/// x rounded to float, through a volatile so that the compiler must keep the rounding. GCC 12's
/// SLP vectorizer at -O2 was seen to replace (double)(float)x by x for vectorized pairs of
/// components (x and y of a vec3), which changed cases between -O0 and -O2 builds.
inline float round_float(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

inline glm::vec3 to_float(const DVec& v) { return {round_float(v.x), round_float(v.y), round_float(v.z)}; }
inline DVec to_double(const glm::vec3& v) { return {v.x, v.y, v.z}; }

/// Three uniform draws in [a, b), x first. (Draws go through statements or braced lists only: the
/// order in which function arguments and operands are evaluated is unspecified and does change
/// with the optimisation level.)
inline DVec uniform3(Rng& r, double a, double b) {
  const double x = r.uniform(a, b), y = r.uniform(a, b), z = r.uniform(a, b);
  return {x, y, z};
}

/// Uniform on the unit sphere (rejection from the cube), in double.
inline DVec random_unit(Rng& r) {
  for (int tries = 0; tries < 64; ++tries) {
    const DVec v = uniform3(r, -1, 1);
    const double l2 = dot(v, v);
    if (l2 > 1e-4 && l2 <= 1.0) return v / std::sqrt(l2);
  }
  return {0, 0, 1};
}

}  // namespace isect::gen::detail
