// isect/ray.h — one ray (Ray) and a structure-of-arrays batch of rays (RayBatch).
//
// A ray is the segment { org + t·dir : t ∈ [tnear, tfar] } (closed interval). It is *valid* when
// every component of org and dir and both tnear and tfar are finite and tnear ≤ tfar; an invalid
// ray misses everything and is reported with HitStatus::kInvalid. Direction components with
// |d| < 2^-126 (subnormals) are read as a zero of the same sign by every kernel and by the exact
// reference, which is what DAZ does in hardware. See docs/semantics.md.
#pragma once

#include <glm/vec3.hpp>

#include <cmath>
#include <cstddef>
#include <limits>

#include "isect/aligned.h"

namespace isect {

/// Largest finite float: the default tfar (an infinite tfar makes the ray invalid).
inline constexpr float kMaxFloat = std::numeric_limits<float>::max();
/// Direction components below this magnitude are read as signed zeros.
inline constexpr float kMinNormal = 0x1p-126f;

struct Ray {
  glm::vec3 org{0.0f};
  glm::vec3 dir{0.0f, 0.0f, 1.0f};
  float tnear = 0.0f;
  float tfar = kMaxFloat;
};

/// Direction component as every kernel reads it: subnormals become a zero of the same sign.
inline float canonical_dir(float d) { return std::fabs(d) < kMinNormal ? std::copysign(0.0f, d) : d; }

/// True when the ray takes part in intersection at all (finite everything, tnear ≤ tfar).
inline bool is_valid(const Ray& r) {
  const float v[8] = {r.org.x, r.org.y, r.org.z, r.dir.x, r.dir.y, r.dir.z, r.tnear, r.tfar};
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return r.tnear <= r.tfar;
}

/// Rays in structure-of-arrays form: org[axis][i], dir[axis][i], tnear[i], tfar[i].
/// Every array is kAlignment-aligned and holds padded_count(size()) entries; padding lanes are
/// invalid rays (tnear = 1 > tfar = 0) so a kernel can always run whole packets.
class RayBatch {
 public:
  RayBatch() = default;
  explicit RayBatch(std::size_t n) { resize(n); }

  void resize(std::size_t n) {
    n_ = n;
    const std::size_t p = padded_count(n);
    for (int a = 0; a < 3; ++a) {
      org_[a].assign(p, 0.0f);
      dir_[a].assign(p, 0.0f);
    }
    tnear_.assign(p, 1.0f);
    tfar_.assign(p, 0.0f);
  }
  std::size_t size() const { return n_; }
  std::size_t padded_size() const { return tnear_.size(); }

  void set(std::size_t i, const Ray& r) {
    for (int a = 0; a < 3; ++a) {
      org_[a][i] = r.org[a];
      dir_[a][i] = r.dir[a];
    }
    tnear_[i] = r.tnear;
    tfar_[i] = r.tfar;
  }
  Ray get(std::size_t i) const {
    Ray r;
    for (int a = 0; a < 3; ++a) {
      r.org[a] = org_[a][i];
      r.dir[a] = dir_[a][i];
    }
    r.tnear = tnear_[i];
    r.tfar = tfar_[i];
    return r;
  }

  const float* org(int axis) const { return org_[axis].data(); }
  const float* dir(int axis) const { return dir_[axis].data(); }
  const float* tnear() const { return tnear_.data(); }
  const float* tfar() const { return tfar_.data(); }
  float* org(int axis) { return org_[axis].data(); }
  float* dir(int axis) { return dir_[axis].data(); }
  float* tnear() { return tnear_.data(); }
  float* tfar() { return tfar_.data(); }

 private:
  std::size_t n_ = 0;
  AlignedVector<float> org_[3], dir_[3], tnear_, tfar_;
};

}  // namespace isect
