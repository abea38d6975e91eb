// perf/src/native_common.h — what the plain baseline units (native.cpp, native_double.cpp) share:
// the ray-validity test and the direction reading of their obliged loops. Internal to isect::perf;
// plain C++ so that each unit's auto-vectorizer sees it inline.
#pragma once

#include <cmath>

namespace isect::perf::native {

// The validity of a ray (ray.h is_valid) as the obliged loops test it: x·0 is ±0 for a finite x and
// NaN for NaN or ±inf, so the sum of the eight products is 0 exactly when all eight are finite.
// Plain C++, and the cheapest form the auto-vectorizer was found to make of it: eight
// std::isfinite tests joined with & halved the sphere loop's rate (twice what this costs).
inline bool finite_ray(float ox, float oy, float oz, float dx, float dy, float dz, float tn, float tf) {
  const float z = ((ox * 0.0f + oy * 0.0f) + (oz * 0.0f + dx * 0.0f)) + ((dy * 0.0f + dz * 0.0f) + (tn * 0.0f + tf * 0.0f));
  return (z == 0.0f) & (tn <= tf);
}

// A direction component as the kernels read it when kCanonical: below 2^-126 in magnitude, a zero
// of its sign (ray.h canonical_dir); as given otherwise.
template <bool kCanonical>
inline float read_dir(float d) {
  if constexpr (kCanonical) return std::fabs(d) < 0x1p-126f ? std::copysign(0.0f, d) : d;
  else return d;
}

}  // namespace isect::perf::native
