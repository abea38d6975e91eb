// perf/src/native_common.h — what the plain baseline units (native.cpp, native_double.cpp) share:
// the ray-validity test, the direction reading, the outputs of the obliged Möller loops and the
// switch from a run-time level to the loop compiled for it. Internal to isect::perf;
// plain C++ so that each unit's auto-vectorizer sees it inline.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "isect/perf/baseline.h"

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

// What an obliged Möller loop of level L (baseline.h MollerObligation) writes for ray i: t (+inf on
// a miss), from kId on the id (0 / −1) and sub-index (−1: a triangle of its own has none), and the
// status (1 / 0, and −1 for an invalid ray from kInvalidStatus on).
template <int L>
inline void put_moller_level(std::size_t i, bool valid, bool hit, float th, float* __restrict t,
                             std::int32_t* __restrict id, std::int32_t* __restrict sub,
                             std::int32_t* __restrict status) {
  t[i] = hit ? th : std::numeric_limits<float>::infinity();
  if constexpr (L >= 3) {
    id[i] = hit ? 0 : -1;
    sub[i] = -1;
  }
  if constexpr (L >= 2) status[i] = valid ? (hit ? 1 : 0) : -1;
  else status[i] = hit ? 1 : 0;
}

// Calls body.template operator()<L>() with the level `upto` as the constant L (0 for kNone … 4 for
// kSubnormalDirections): the one switch from a run-time level to the compiled loop of that level.
template <class Body>
void with_moller_level(MollerObligation upto, Body&& body) {
  switch (upto) {
    case MollerObligation::kNone: return body.template operator()<0>();
    case MollerObligation::kInvalidMiss: return body.template operator()<1>();
    case MollerObligation::kInvalidStatus: return body.template operator()<2>();
    case MollerObligation::kId: return body.template operator()<3>();
    case MollerObligation::kSubnormalDirections: return body.template operator()<4>();
  }
}

}  // namespace isect::perf::native
