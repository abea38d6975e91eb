// isect/quadric/shape_block.h — one ray × M disks, planes, cylinders or ellipsoids, SIMD across
// the primitives (the shape of a BVH leaf), as quadric/sphere_block.h does for spheres.
//
// A ShapeBlock<P> holds each primitive as its kernel reads it: the lanes of its broadcast
// (broadcast_planar, broadcast_cylinder, broadcast_ellipsoid at K = 1, so the per-primitive scalar
// work — a frame, a radius's power of two, the ellipsoid's map — is done once, when the block is
// built), transposed to one array per float of that broadcast, padded to a multiple of kMaxWidth.
// A cylinder's `caps` flag is a per-slot mask instead (the kernel is run with caps on and cap hits
// of uncapped slots are dropped; the pieces are independent, so the side roots are unchanged).
// Degenerate primitives (is_degenerate) and padding slots hold the default primitive and a live
// mask of false: they never hit, whatever arithmetic their lanes do.
//
// The ray is precomputed once and broadcast; K primitives are tested per step. Results per slot: a
// hit bit and the primitive's nearest hit in [tnear, tfar] — the root for disks and planes, t0 if
// it is a hit else t1 for ellipsoids, the first piece of least t in sub order for cylinders — 0
// where missed. Semantics and contracts are exactly those of the kernel (quadric/planar.h,
// cylinder.h, ellipsoid.h): the same lane arithmetic, so t and the hit bit are bit-identical to
// the scalar entry points (intersect_disk, intersect_plane, intersect_cylinder,
// intersect_ellipsoid) and across widths.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "isect/aligned.h"
#include "isect/quadric/cylinder.h"
#include "isect/quadric/ellipsoid.h"
#include "isect/quadric/planar.h"

namespace isect {

/// Per primitive type: its lanes at width K, how many floats they are, and the broadcast.
template <class P>
struct ShapeLanes;

template <>
struct ShapeLanes<Disk> {
  template <int K>
  using Lanes = PlanarK<K>;
  static constexpr int kFloats = sizeof(PlanarK<1>) / sizeof(float);
  static PlanarK<1> broadcast(const Disk& d) { return broadcast_planar<1>(d); }
};

template <>
struct ShapeLanes<Plane> {
  template <int K>
  using Lanes = PlanarK<K>;
  static constexpr int kFloats = sizeof(PlanarK<1>) / sizeof(float);
  static PlanarK<1> broadcast(const Plane& p) { return broadcast_planar<1>(p); }
};

template <>
struct ShapeLanes<Cylinder> {
  template <int K>
  using Lanes = CylinderK<K>;
  // Every float before the trailing `caps` flag.
  static constexpr int kFloats = offsetof(CylinderK<1>, caps) / sizeof(float);
  static CylinderK<1> broadcast(const Cylinder& c) { return broadcast_cylinder<1>(c); }
};

template <>
struct ShapeLanes<Ellipsoid> {
  template <int K>
  using Lanes = EllipsoidK<K>;
  static constexpr int kFloats = sizeof(EllipsoidK<1>) / sizeof(float);
  static EllipsoidK<1> broadcast(const Ellipsoid& e) { return broadcast_ellipsoid<1>(e); }
};

/// A read-only view of a block: what the kernels take (the same for every primitive type).
struct ShapeBlockView {
  const float* const* lanes;  ///< lanes[j][m]: float j of slot m's broadcast
  const std::uint32_t* live;  ///< 1: a primitive; 0: degenerate or padding
  const std::uint32_t* caps;  ///< cylinders: 1 where capped; else null
  std::size_t count;          ///< padded count (multiple of kMaxWidth)
};

/// M primitives of type P in transposed form.
template <class P>
class ShapeBlock {
 public:
  static constexpr int kFloats = ShapeLanes<P>::kFloats;

  ShapeBlock() { lanes(); }
  explicit ShapeBlock(const std::vector<P>& prims) : m_(prims.size()) {
    const std::size_t p = padded_count(m_);
    const auto fill = ShapeLanes<P>::broadcast(P{});
    float filler[kFloats];
    std::memcpy(filler, &fill, sizeof filler);
    for (int j = 0; j < kFloats; ++j) data_[j].assign(p, filler[j]);
    live_.assign(p, 0u);
    caps_.assign(p, 0u);
    for (std::size_t i = 0; i < m_; ++i) {
      if (is_degenerate(prims[i])) continue;
      const auto b = ShapeLanes<P>::broadcast(prims[i]);
      float f[kFloats];
      std::memcpy(f, &b, sizeof f);
      for (int j = 0; j < kFloats; ++j) data_[j][i] = f[j];
      live_[i] = 1u;
      if constexpr (std::is_same_v<P, Cylinder>) caps_[i] = prims[i].caps ? 1u : 0u;
    }
    lanes();
  }
  ShapeBlock(const ShapeBlock&) = delete;
  ShapeBlock& operator=(const ShapeBlock&) = delete;

  std::size_t size() const { return m_; }
  std::size_t padded_size() const { return live_.size(); }
  ShapeBlockView view() const {
    return ShapeBlockView{ptrs_, live_.data(), std::is_same_v<P, Cylinder> ? caps_.data() : nullptr, padded_size()};
  }

 private:
  void lanes() {
    for (int j = 0; j < kFloats; ++j) ptrs_[j] = data_[j].data();
  }
  std::size_t m_ = 0;
  AlignedVector<float> data_[kFloats];
  const float* ptrs_[kFloats];
  AlignedVector<std::uint32_t> live_, caps_;
};

namespace shape_block_detail {

/// Slots m … m+K−1 of a block as the broadcast lanes of the kernel.
template <class P, int K>
ISECT_INLINE typename ShapeLanes<P>::template Lanes<K> load_lanes(const ShapeBlockView& b, std::size_t m) {
  using L = typename ShapeLanes<P>::template Lanes<K>;
  static_assert(std::is_trivially_copyable_v<L>);
  L s;
  unsigned char* dst = reinterpret_cast<unsigned char*>(&s);
  for (int j = 0; j < ShapeLanes<P>::kFloats; ++j) {
    const vfloat<K> v = load<K>(b.lanes[j] + m);
    std::memcpy(dst + j * sizeof(vfloat<K>), &v, sizeof v);
  }
  if constexpr (std::is_same_v<P, Cylinder>) s.caps = true;  // per slot below
  return s;
}

template <int K>
ISECT_INLINE vbool<K> load_mask(const std::uint32_t* p, std::size_t m) {
  return load<K>(reinterpret_cast<const std::int32_t*>(p) + m) == vint<K>(1);
}

/// The nearest hit of one step: per lane hit and t (0 where missed).
template <int K>
struct Nearest {
  vbool<K> hit;
  vfloat<K> t;
};

template <class Policy, class P, int K>
ISECT_INLINE Nearest<K> nearest(const typename Policy::template Kernel<K>::Ray& r, const ShapeBlockView& b,
                                std::size_t m) {
  using F = vfloat<K>;
  const auto s = load_lanes<P, K>(b, m);
  const vbool<K> live = load_mask<K>(b.live, m);
  if constexpr (std::is_same_v<P, Disk> || std::is_same_v<P, Plane>) {
    const PlanarTestResult<K> h = Policy::template Kernel<K>::test(r, s);
    const vbool<K> hit = h.hit & live;
    return {hit, select(hit, h.t, F(0.0f))};
  } else if constexpr (std::is_same_v<P, Ellipsoid>) {
    const SphereTestResult<K> h = ellipsoid_test<Policy, K>(r, s);
    // Masks as named values: with K = 1 they are bools.
    const vbool<K> h0 = h.hit0 & live, h1 = h.hit1 & live;
    const vbool<K> either = h0 | h1;
    return {either, select(h0, h.t0, select(h1, h.t1, F(0.0f)))};
  } else {
    const CylinderTestResult<K> h = Policy::template Kernel<K>::test(r, s);
    const vbool<K> capped = load_mask<K>(b.caps, m);
    vbool<K> any = splat_mask<K>(false);
    F best(0.0f);
    for (int p = 0; p < kCylPieces; ++p) {
      vbool<K> hp = h.hit[p] & live;
      if (p == kCylCap0 || p == kCylCap1) hp = hp & capped;
      const vbool<K> first = !any, nearer = h.t[p] < best;
      const vbool<K> upd = hp & (first | nearer);
      best = select(upd, h.t[p], best);
      any = any | hp;
    }
    return {any, best};
  }
}

}  // namespace shape_block_detail

/// Tests one ray against every primitive of the block, K at a time, with the kernel of Policy.
/// Writes t[m] for every padded slot (the nearest hit, 0 where missed) and sets bit m of
/// hit_words[m / 32] for each primitive hit.
template <class Policy, class P, int K>
ISECT_INLINE void intersect_shape_block(const Ray& ray, const ShapeBlockView& block, float* t,
                                        std::uint32_t* hit_words) {
  using Kernel = typename Policy::template Kernel<K>;
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<K>(ray));
  for (std::size_t w = 0; w < block.count / 32 + (block.count % 32 != 0); ++w) hit_words[w] = 0;
  for (std::size_t m = 0; m < block.count; m += K) {
    const shape_block_detail::Nearest<K> h = shape_block_detail::nearest<Policy, P, K>(r, block, m);
    store<K>(t + m, h.t);
    hit_words[m / 32] |= movemask(h.hit) << (m % 32);
  }
}

}  // namespace isect
