// isect/quadric/sphere_block.h — one ray × M spheres, SIMD across spheres (the shape of a BVH leaf
// of particles, atoms or sample points).
//
// The spheres sit in a SphereBlock: structure of arrays (centre x, y, z, radius) plus the per-sphere
// powers of two of broadcast_sphere() (sphere_common.h), computed once when the block is built,
// padded to a multiple of kMaxWidth. Degenerate spheres (is_degenerate) and padding slots hold a
// NaN centre and radius 0, which every sphere kernel misses (its b, or its discriminant, is NaN).
// The ray is precomputed once and broadcast; K spheres are tested per step. Results per sphere: a
// hit bit and the sphere's nearer root in [tnear, tfar] (t0 if it is in the segment, else t1: a
// ray starting inside gets its exit, as a closest query reports it).
// Semantics and contracts are exactly those of the kernel (quadric/sphere.h): the same lane
// arithmetic, so t and the hit bit are bit-identical to intersect_sphere() and across widths.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "isect/aligned.h"
#include "isect/quadric/sphere.h"

namespace isect {

/// A read-only view of a block: what the kernels take.
struct SphereBlockView {
  const float* c[3];       ///< centre, per axis
  const float* r;          ///< radius
  const float* inv_scale;  ///< 2^-e, e = ilogb(radius) clamped (SphereK)
  const float* scale;      ///< 2^e
  const float* r_scaled;   ///< radius · 2^-e
  std::size_t count;       ///< padded count (multiple of kMaxWidth)
};

/// M spheres in structure-of-arrays form with their scale factors.
class SphereBlock {
 public:
  SphereBlock() = default;
  explicit SphereBlock(const std::vector<Sphere>& spheres) {
    m_ = spheres.size();
    const std::size_t p = padded_count(m_);
    for (auto& a : c_) a.assign(p, std::numeric_limits<float>::quiet_NaN());
    for (auto* a : {&r_, &inv_scale_, &scale_, &r_scaled_}) a->assign(p, 0.0f);
    for (std::size_t i = 0; i < m_; ++i) {
      if (is_degenerate(spheres[i])) continue;
      const SphereK<1> s = broadcast_sphere<1>(spheres[i]);
      for (int a = 0; a < 3; ++a) c_[a][i] = s.c[a];
      r_[i] = s.r;
      inv_scale_[i] = s.inv_scale;
      scale_[i] = s.scale;
      r_scaled_[i] = s.r_scaled;
    }
  }
  std::size_t size() const { return m_; }
  std::size_t padded_size() const { return r_.size(); }
  SphereBlockView view() const {
    SphereBlockView v{};
    for (int a = 0; a < 3; ++a) v.c[a] = c_[a].data();
    v.r = r_.data();
    v.inv_scale = inv_scale_.data();
    v.scale = scale_.data();
    v.r_scaled = r_scaled_.data();
    v.count = padded_size();
    return v;
  }

 private:
  std::size_t m_ = 0;
  AlignedVector<float> c_[3], r_, inv_scale_, scale_, r_scaled_;
};

/// Spheres m … m+K−1 of a block, as broadcast_sphere() would give each of them.
template <int K>
ISECT_INLINE SphereK<K> load_block_sphere(const SphereBlockView& b, std::size_t m) {
  SphereK<K> s;
  for (int a = 0; a < 3; ++a) s.c[a] = load<K>(b.c[a] + m);
  s.r = load<K>(b.r + m);
  s.inv_scale = load<K>(b.inv_scale + m);
  s.scale = load<K>(b.scale + m);
  s.r_scaled = load<K>(b.r_scaled + m);
  return s;
}

/// Tests one ray against every sphere of the block, K spheres at a time. Writes t[m] for every
/// padded slot (the nearer root in the segment, 0 where missed) and sets bit m of hit_words[m / 32]
/// for each sphere hit.
template <class Policy, int K>
ISECT_INLINE void intersect_sphere_block(const Ray& ray, const SphereBlockView& block, float* t,
                                         std::uint32_t* hit_words) {
  using Kernel = typename Policy::template Kernel<K>;
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<K>(ray));
  for (std::size_t w = 0; w < block.count / 32 + (block.count % 32 != 0); ++w) hit_words[w] = 0;
  for (std::size_t m = 0; m < block.count; m += K) {
    const SphereTestResult<K> h = sphere_test<Policy, K>(r, load_block_sphere<K>(block, m));
    const vbool<K> hit = h.hit0 | h.hit1;
    store<K>(t + m, select(h.hit0, h.t0, select(h.hit1, h.t1, vfloat<K>(0.0f))));
    hit_words[m / 32] |= movemask(hit) << (m % 32);
  }
}

}  // namespace isect
