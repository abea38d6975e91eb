// isect/quadric/shape_block.h — one ray × M disks, planes, cylinders, cones, ellipsoids or general
// quadrics, SIMD across the primitives (the shape of a BVH leaf), as quadric/sphere_block.h does for
// spheres.
//
// A ShapeBlock<P> holds each primitive as its kernel reads it: the float lanes of its broadcast
// (broadcast_planar, broadcast_cylinder, broadcast_cone, broadcast_ellipsoid, broadcast_quadric at
// K = 1, so the per-primitive scalar work — a frame, a radius's power of two, the ellipsoid's map,
// the quadric's shift — is done once, when the block is built), transposed to one array per float,
// padded to a multiple of kMaxWidth. The broadcasts' non-float members are not lanes: the
// cylinder's `caps` and the cone's `cap0`, `cap1` become per-slot masks (the kernel is run with
// every cap on and cap hits of slots without that cap are dropped; the pieces are independent, so
// the side roots are unchanged), and the doubles the cone and the quadric keep for their normals
// are left out (a block reports t only).
// Degenerate primitives (is_degenerate) and padding slots hold the default primitive and a live
// mask of false: they never hit, whatever arithmetic their lanes do.
//
// The ray is precomputed once and broadcast; K primitives are tested per step. Results per slot: a
// hit bit and the primitive's nearest hit in [tnear, tfar] — the root for disks and planes, t0 if
// it is a hit else t1 for ellipsoids and quadrics, the first piece of least t in sub order for
// cylinders and cones — 0 where missed. Semantics and contracts are exactly those of the kernel
// (quadric/planar.h, cylinder.h, cone.h, ellipsoid.h, general.h): the same lane arithmetic, so t and
// the hit bit are bit-identical to the scalar entry points (intersect_disk, intersect_plane,
// intersect_cylinder, intersect_cone, intersect_ellipsoid, intersect_quadric) and across widths.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "isect/aligned.h"
#include "isect/quadric/cone.h"
#include "isect/quadric/cylinder.h"
#include "isect/quadric/ellipsoid.h"
#include "isect/quadric/general.h"
#include "isect/quadric/planar.h"

namespace isect {

/// Per primitive type: its lanes at width K, the float runs of the broadcast that are lanes
/// ({byte offset at K = 1, count}; at width K the same members, so offset·K), and the broadcast.
/// Cap flags and doubles lie outside the runs.
struct FloatRun {
  std::size_t offset;  ///< bytes from the start of Lanes<1>
  int count;           ///< floats
};

template <class P>
struct ShapeLanes;

template <>
struct ShapeLanes<Disk> {
  template <int K>
  using Lanes = PlanarK<K>;
  static constexpr FloatRun kRuns[] = {{0, sizeof(PlanarK<1>) / sizeof(float)}};
  static PlanarK<1> broadcast(const Disk& d) { return broadcast_planar<1>(d); }
};

template <>
struct ShapeLanes<Plane> {
  template <int K>
  using Lanes = PlanarK<K>;
  static constexpr FloatRun kRuns[] = {{0, sizeof(PlanarK<1>) / sizeof(float)}};
  static PlanarK<1> broadcast(const Plane& p) { return broadcast_planar<1>(p); }
};

template <>
struct ShapeLanes<Cylinder> {
  template <int K>
  using Lanes = CylinderK<K>;
  // Every float before the trailing `caps` flag.
  static constexpr FloatRun kRuns[] = {{0, offsetof(CylinderK<1>, caps) / sizeof(float)}};
  static CylinderK<1> broadcast(const Cylinder& c) { return broadcast_cylinder<1>(c); }
};

template <>
struct ShapeLanes<Cone> {
  template <int K>
  using Lanes = ConeK<K>;
  // The enclosing cylinder's floats, then the cone's own up to the double slope (normals only).
  static constexpr FloatRun kRuns[] = {
      {0, offsetof(CylinderK<1>, caps) / sizeof(float)},
      {offsetof(ConeK<1>, r0), (offsetof(ConeK<1>, slope_d) - offsetof(ConeK<1>, r0)) / sizeof(float)}};
  static ConeK<1> broadcast(const Cone& c) { return broadcast_cone<1>(c); }
};

template <>
struct ShapeLanes<Ellipsoid> {
  template <int K>
  using Lanes = EllipsoidK<K>;
  static constexpr FloatRun kRuns[] = {{0, sizeof(EllipsoidK<1>) / sizeof(float)}};
  static EllipsoidK<1> broadcast(const Ellipsoid& e) { return broadcast_ellipsoid<1>(e); }
};

template <>
struct ShapeLanes<Quadric> {
  template <int K>
  using Lanes = QuadricK<K>;
  // Every float before the doubles of the normal.
  static constexpr FloatRun kRuns[] = {{0, offsetof(QuadricK<1>, lin) / sizeof(float)}};
  static QuadricK<1> broadcast(const Quadric& q) { return broadcast_quadric<1>(q); }
};

namespace shape_block_detail {

template <class P>
constexpr int float_count() {
  int n = 0;
  for (const FloatRun& r : ShapeLanes<P>::kRuns) n += r.count;
  return n;
}

/// The lanes of one K = 1 broadcast, run after run.
template <class P>
void to_floats(const typename ShapeLanes<P>::template Lanes<1>& b, float* out) {
  const unsigned char* src = reinterpret_cast<const unsigned char*>(&b);
  for (const FloatRun& r : ShapeLanes<P>::kRuns) {
    std::memcpy(out, src + r.offset, static_cast<std::size_t>(r.count) * sizeof(float));
    out += r.count;
  }
}

}  // namespace shape_block_detail

/// A read-only view of a block: what the kernels take (the same for every primitive type).
struct ShapeBlockView {
  const float* const* lanes;  ///< lanes[j][m]: float j of slot m's broadcast
  const std::uint32_t* live;  ///< 1: a primitive; 0: degenerate or padding
  const std::uint32_t* caps[2];  ///< cylinders and cones: 1 where the cap at p0 (caps[0]) or p1 (caps[1])
                                 ///< is there; else null
  std::size_t count;          ///< padded count (multiple of kMaxWidth)
};

/// M primitives of type P in transposed form.
template <class P>
class ShapeBlock {
 public:
  static constexpr int kFloats = shape_block_detail::float_count<P>();
  static constexpr bool kCaps = std::is_same_v<P, Cylinder> || std::is_same_v<P, Cone>;

  ShapeBlock() { lanes(); }
  explicit ShapeBlock(const std::vector<P>& prims) : m_(prims.size()) {
    const std::size_t p = padded_count(m_);
    float filler[kFloats];
    shape_block_detail::to_floats<P>(ShapeLanes<P>::broadcast(P{}), filler);
    for (int j = 0; j < kFloats; ++j) data_[j].assign(p, filler[j]);
    live_.assign(p, 0u);
    for (auto& c : caps_) c.assign(p, 0u);
    for (std::size_t i = 0; i < m_; ++i) {
      if (is_degenerate(prims[i])) continue;
      const auto b = ShapeLanes<P>::broadcast(prims[i]);
      float f[kFloats];
      shape_block_detail::to_floats<P>(b, f);
      for (int j = 0; j < kFloats; ++j) data_[j][i] = f[j];
      live_[i] = 1u;
      if constexpr (std::is_same_v<P, Cylinder>) caps_[0][i] = caps_[1][i] = b.caps ? 1u : 0u;
      if constexpr (std::is_same_v<P, Cone>) {
        caps_[0][i] = b.cap0 ? 1u : 0u;
        caps_[1][i] = b.cap1 ? 1u : 0u;
      }
    }
    lanes();
  }
  ShapeBlock(const ShapeBlock&) = delete;
  ShapeBlock& operator=(const ShapeBlock&) = delete;

  std::size_t size() const { return m_; }
  std::size_t padded_size() const { return live_.size(); }
  ShapeBlockView view() const {
    return ShapeBlockView{ptrs_, live_.data(), {kCaps ? caps_[0].data() : nullptr, kCaps ? caps_[1].data() : nullptr},
                          padded_size()};
  }

 private:
  void lanes() {
    for (int j = 0; j < kFloats; ++j) ptrs_[j] = data_[j].data();
  }
  std::size_t m_ = 0;
  AlignedVector<float> data_[kFloats];
  const float* ptrs_[kFloats];
  AlignedVector<std::uint32_t> live_, caps_[2];
};

namespace shape_block_detail {

/// Slots m … m+K−1 of a block as the broadcast lanes of the kernel.
template <class P, int K>
ISECT_INLINE typename ShapeLanes<P>::template Lanes<K> load_lanes(const ShapeBlockView& b, std::size_t m) {
  using L = typename ShapeLanes<P>::template Lanes<K>;
  static_assert(std::is_trivially_copyable_v<L>);
  // The runs are K = 1 offsets scaled by K: members of vfloat<K> (4K bytes each, 4K-aligned).
  if constexpr (std::is_same_v<P, Cone>) static_assert(offsetof(ConeK<K>, r0) == offsetof(ConeK<1>, r0) * K);
  L s;
  unsigned char* dst = reinterpret_cast<unsigned char*>(&s);
  int j = 0;
  for (const FloatRun& run : ShapeLanes<P>::kRuns)
    for (int k = 0; k < run.count; ++k, ++j) {
      const vfloat<K> v = load<K>(b.lanes[j] + m);
      std::memcpy(dst + run.offset * K + static_cast<std::size_t>(k) * sizeof(vfloat<K>), &v, sizeof v);
    }
  // Every cap on; the per-slot masks drop the missing ones (nearest()).
  if constexpr (std::is_same_v<P, Cylinder>) s.caps = true;
  if constexpr (std::is_same_v<P, Cone>) {
    s.cyl.caps = true;
    s.cap0 = s.cap1 = true;
  }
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
  } else if constexpr (std::is_same_v<P, Ellipsoid> || std::is_same_v<P, Quadric>) {
    SphereTestResult<K> h;
    if constexpr (std::is_same_v<P, Ellipsoid>) h = ellipsoid_test<Policy, K>(r, s);
    else h = quadric_test<Policy, K>(r, s);
    // Masks as named values: with K = 1 they are bools.
    const vbool<K> h0 = h.hit0 & live, h1 = h.hit1 & live;
    const vbool<K> either = h0 | h1;
    return {either, select(h0, h.t0, select(h1, h.t1, F(0.0f)))};
  } else {
    const CylinderTestResult<K> h = Policy::template Kernel<K>::test(r, s);
    const vbool<K> capped[2] = {load_mask<K>(b.caps[0], m), load_mask<K>(b.caps[1], m)};
    vbool<K> any = splat_mask<K>(false);
    F best(0.0f);
    for (int p = 0; p < kCylPieces; ++p) {
      vbool<K> hp = h.hit[p] & live;
      if (p == kCylCap0) hp = hp & capped[0];
      if (p == kCylCap1) hp = hp & capped[1];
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
