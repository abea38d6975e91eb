// isect/offset_common.h — the double-precision helpers of the origin offsets for secondary rays
// (triangle/offset.h, quadric/sphere_offset.h): small vector operations in double and rounding a
// double to the float on a chosen side.
#pragma once

#include <glm/vec3.hpp>

#include <cmath>
#include <limits>

#include "isect/platform.h"

namespace isect::offset_detail {

struct Dvec {
  double x, y, z;
};
inline Dvec d(const glm::vec3& v) { return {v.x, v.y, v.z}; }
inline Dvec sub(Dvec a, Dvec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Dvec cross(Dvec a, Dvec b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double dot(Dvec a, Dvec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(Dvec a) { return std::sqrt(dot(a, a)); }

/// x rounded to float, then moved one float further when the rounding went against `towards`
/// (> 0: not below x; < 0: not above x; 0: nearest).
inline float round_away(double x, double towards) {
  const float f = narrow_to_float(x);
  if (towards > 0.0 && static_cast<double>(f) < x) return std::nextafter(f, std::numeric_limits<float>::infinity());
  if (towards < 0.0 && static_cast<double>(f) > x) return std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace isect::offset_detail
