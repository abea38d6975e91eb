// Draws the surface-primitive generators share (sphere.cpp, planar.cpp): non-finite and subnormal
// values and the ways a ray is made invalid.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "counter_rng.h"
#include "isect/ray.h"

namespace isect::gen::detail {

/// NaN, +inf or −inf.
inline float bad_float(Rng& r) {
  const float bad[3] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()};
  return bad[r.below(3)];
}

/// A subnormal of random sign: |x| in [2^-149, 2^-126), below kMinNormal.
inline float subnormal(Rng& r) {
  const double m = 1.0 + r.unit();
  const float x = round_float(std::ldexp(m, -127 - r.below(23)));
  return r.coin() ? x : -x;
}

/// The end of a ray at (or one ulp beside) a root in double of a·t² + 2b·t + c = 0 (a = d·d of the
/// quadric's line): the first root at or after 0 (the other one in four times), the closest
/// approach −b/a for a line that misses; for a quarter of those tnear = tfar as well.
inline void end_near_root(Rng& r, Ray& ray, double a, double b, double c) {
  double t = a > 0.0 ? -b / a : 0.0;
  const double disc = b * b - a * c;
  if (a > 0.0 && disc >= 0.0) {
    const double sq = std::sqrt(disc);
    const double t0 = (-b - sq) / a, t1 = (-b + sq) / a;
    t = t0 >= 0.0 || r.one_in(4) ? t0 : t1;
  }
  if (!std::isfinite(t)) t = 0.0;
  float tf = round_float(std::clamp(t, 0.0, static_cast<double>(kMaxFloat)));
  const int nudge = r.below(3) - 1;
  if (nudge < 0) tf = std::nextafter(tf, -kMaxFloat);
  if (nudge > 0) tf = std::nextafter(tf, kMaxFloat);
  tf = std::clamp(tf, ray.tnear, kMaxFloat);
  ray.tfar = tf;
  if (r.one_in(4)) ray.tnear = tf;
}

/// Makes a ray invalid in one of the ways is_valid() rejects (as the other families do).
inline void corrupt(Rng& r, Ray& ray) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  auto component = [&]() -> float& {
    const int k = r.below(6);
    return k < 3 ? ray.org[k] : ray.dir[k - 3];
  };
  switch (r.below(8)) {
    case 0: component() = nan; break;
    case 1: component() = inf; break;
    case 2: component() = -inf; break;
    case 3: ray.tfar = inf; break;
    case 4: {
      ray.tnear = round_float(r.uniform(0, 4));
      ray.tfar = r.coin() ? std::nextafter(ray.tnear, -kMaxFloat) : ray.tnear - 1.0f;
      break;
    }
    case 5: ray.tnear = -inf; break;
    case 6:
      if (r.coin()) ray.tnear = nan;
      else ray.tfar = nan;
      break;
    default:
      component() = nan;
      component() = r.coin() ? inf : nan;
      ray.tfar = inf;
      break;
  }
}

}  // namespace isect::gen::detail
