// The quadric family (sphere.naive, sphere.stable, sphere.double, disk.fast, disk.stable, plane.fast,
// plane.stable, cylinder.fast, cylinder.stable,
// ellipsoid.fast, ellipsoid.stable, cone.fast, cone.stable, quadric.fast, quadric.stable) at one ISA. Compiled once per
// ISA with ISECT_TARGET_ISA = 0…3 and that ISA's flags (kernels/CMakeLists.txt).
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

#include "isect/quadric.h"
#include "quadric_jobs.h"
#include "store_out.h"

#ifndef ISECT_TARGET_ISA
#error "ISECT_TARGET_ISA must be defined by the build"
#endif

namespace isect::detail {
namespace {

constexpr int kK = ISECT_TARGET_ISA == 0 ? 1 : ISECT_TARGET_ISA == 1 ? 4 : ISECT_TARGET_ISA == 2 ? 8 : 16;
static_assert(kWidthAvailable<kK>, "this unit is not compiled with the flags its ISA needs");

using F = vfloat<kK>;
using I = vint<kK>;
using B = vbool<kK>;

/// Buffers all-hits records and hands them to the sink in blocks.
class RecordBuffer {
 public:
  explicit RecordBuffer(const HitSink& s) : sink_(s) {}
  ~RecordBuffer() { flush(); }
  void push(const HitRecord& r) {
    std::memcpy(storage_ + n_ * sizeof(HitRecord), &r, sizeof(HitRecord));
    if (++n_ == kCap) flush();
  }
  void flush() {
    if (n_ != 0) sink_.emit(sink_.ctx, reinterpret_cast<const HitRecord*>(storage_), n_);
    n_ = 0;
  }

 private:
  static constexpr std::size_t kCap = 512;
  static_assert(std::is_trivially_copyable_v<HitRecord>);
  HitSink sink_;
  alignas(HitRecord) unsigned char storage_[kCap * sizeof(HitRecord)];
  std::size_t n_ = 0;
};

/// One record per lane of `mask`, root `sub` of primitive m (Final: SphereFinal, PlanarFinal or
/// CylinderFinal).
template <class Final>
ISECT_INLINE void emit(RecordBuffer& records, B mask, std::size_t first, std::int32_t id, std::int32_t sub, F t,
                       const Final& fin, Fields f) {
  std::uint32_t bits = movemask(mask);
  while (bits) {
    const int lane = __builtin_ctz(bits);
    bits &= bits - 1;
    HitRecord rec;
    rec.ray = static_cast<std::uint32_t>(first + lane);
    rec.id = id;
    rec.sub = sub;
    rec.t = extract(t, lane);
    rec.t_exit = rec.t;
    if (f & kFieldNormal) rec.ng = glm::vec3(extract(fin.ng[0], lane), extract(fin.ng[1], lane), extract(fin.ng[2], lane));
    if (f & kFieldUV) {
      rec.u = extract(fin.u, lane);
      rec.v = extract(fin.v, lane);
    }
    records.push(rec);
  }
}

/// The two-root shapes (spheres, ellipsoids, general quadrics) in registers, their test and their fields.
ISECT_INLINE SphereK<kK> broadcast_two_root(const Sphere& s) { return broadcast_sphere<kK>(s); }
ISECT_INLINE EllipsoidK<kK> broadcast_two_root(const Ellipsoid& e) { return broadcast_ellipsoid<kK>(e); }
template <class Policy, class Ray>
ISECT_INLINE SphereTestResult<kK> test_two_root(const Ray& r, const SphereK<kK>& s) { return sphere_test<Policy, kK>(r, s); }
template <class Policy, class Ray>
ISECT_INLINE SphereTestResult<kK> test_two_root(const Ray& r, const EllipsoidK<kK>& e) {
  return ellipsoid_test<Policy, kK>(r, e);
}
/// Spheres and ellipsoids: the kernel's roots before the segment test (their hits are sphere_hits of
/// them); general quadrics clip each root by their box, so they have no such form.
template <class P>
inline constexpr bool kSegmentRoots = std::is_same_v<P, Sphere> || std::is_same_v<P, Ellipsoid>;
// Kernels whose roots come in two halves: Half, first_half (before the square root), second_half.
template <class Kernel>
concept SplitRoots = requires { typename Kernel::Half; };

/// The one-primitive loops of SplitRoots kernels (K > 1): eight packets in two halves, the first
/// half of each (everything before the square root) into a small array, then second(i, b, half)
/// for each packet i, with the ray's tnear, tfar and valid in b (read again from the batch). Each
/// half is a short chain with independent iterations, which the core overlaps better than the
/// long chain of one packet (docs/performance.md); the same bits, packet by packet. Returns the
/// first ray of the rest, which the caller's loop takes.
template <class Kernel, class S, class Second>
ISECT_INLINE std::size_t in_two_halves(const RayArrays& arrays, std::size_t n, const S& s, Second&& second) {
  constexpr int kC = 8;
  std::size_t first = 0;
  for (; first + kC * kK <= n; first += kC * kK) {
    typename Kernel::Half half[kC];
    B valid[kC];
#pragma GCC unroll 1
    for (int u = 0; u < kC; ++u) {
      RayK<kK> rk = load_rays<kK>(arrays, first + u * kK);
      typename Kernel::Ray p = Kernel::precompute(rk);
      half[u] = Kernel::first_half(p, s);
      valid[u] = rk.valid;
    }
#pragma GCC unroll 1
    for (int u = 0; u < kC; ++u) {
      const std::size_t i = first + u * kK;
      SphereRayBase<kK> b;
      b.tnear = load<kK>(arrays.tnear + i);
      b.tfar = load<kK>(arrays.tfar + i);
      b.valid = valid[u];
      second(i, b, half[u]);
    }
  }
  return first;
}
template <class Policy, class Ray, class S>
ISECT_INLINE SphereRoots<kK> roots_two_root(const Ray& r, const S& s) {
  return Policy::template Kernel<kK>::roots(r, s);
}
ISECT_INLINE SphereFinal<kK> finalize_two_root(const SphereRayBase<kK>& r, const SphereK<kK>& s, F t, Fields f) {
  return sphere_finalize<kK>(r, s, t, f);
}
ISECT_INLINE SphereFinal<kK> finalize_two_root(const SphereRayBase<kK>& r, const EllipsoidK<kK>& e, F t, Fields f) {
  return ellipsoid_finalize<kK>(r, e, t, f);
}
// General quadrics: two roots, each also tested against the clip box.
ISECT_INLINE QuadricK<kK> broadcast_two_root(const Quadric& q) { return broadcast_quadric<kK>(q); }
template <class Policy, class Ray>
ISECT_INLINE SphereTestResult<kK> test_two_root(const Ray& r, const QuadricK<kK>& q) {
  return quadric_test<Policy, kK>(r, q);
}
ISECT_INLINE SphereFinal<kK> finalize_two_root(const SphereRayBase<kK>& r, const QuadricK<kK>& q, F t, Fields f) {
  return quadric_finalize<kK>(r, q, t, f);
}

/// Every shape's broadcast to K lanes, by primitive type.
ISECT_INLINE PlanarK<kK> broadcast_prim(const Disk& d) { return broadcast_planar<kK>(d); }
ISECT_INLINE PlanarK<kK> broadcast_prim(const Plane& p) { return broadcast_planar<kK>(p); }
ISECT_INLINE CylinderK<kK> broadcast_prim(const Cylinder& c) { return broadcast_cylinder<kK>(c); }
ISECT_INLINE ConeK<kK> broadcast_prim(const Cone& c) { return broadcast_cone<kK>(c); }
template <class P>
ISECT_INLINE auto broadcast_prim(const P& p) -> decltype(broadcast_two_root(p)) {
  return broadcast_two_root(p);
}

/// A job's primitives in registers' form: the first kCached broadcast once, before the ray loop,
/// the others where they are tested. A broadcast does scalar work (a radius's power of two, a
/// cylinder's frame) that would otherwise repeat for every packet of rays, and most jobs of many
/// rays hold one or a few primitives.
template <class P>
class Broadcasts {
 public:
  using PK = decltype(broadcast_prim(std::declval<const P&>()));
  static constexpr std::size_t kCached = 4;
  explicit Broadcasts(const Job<P>& j) : prims_(j.prims) {
    for (std::size_t m = 0; m < j.count && m < kCached; ++m) cached_[m] = broadcast_prim(prims_[m]);
  }
  ISECT_INLINE const PK& operator[](std::size_t m) {
    if (m < kCached) return cached_[m];
    // Built in place (a prvalue initializing other_ directly): an assignment would block-copy it.
    return *::new (static_cast<void*>(&other_)) PK(broadcast_prim(prims_[m]));
  }

 private:
  const P* prims_;
  PK cached_[kCached];
  PK other_;
};

/// Many rays × M spheres or ellipsoids for one query mode. Primitives are in id order, so keeping
/// the first of equal t gives the tie rule of closest hits; within one t0 < t1 (or one tangent root).
template <class Policy, class P, Query Q, bool kWantFields, class S>
void trace_spheres_mode(const Job<P>& j, S st) {
  using Kernel = typename Policy::template Kernel<kK>;
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const Fields f = j.fields;
  const HitOut out = j.out;
  const F zero(0.0f);
  [[maybe_unused]] RecordBuffer* records = nullptr;
  [[maybe_unused]] alignas(64) unsigned char record_space[sizeof(RecordBuffer)];
  if constexpr (Q == Query::kAll) records = new (record_space) RecordBuffer(j.sink);
  Broadcasts<P> prims(j);
  RayArrays arrays = ray_arrays(rays);
  for (std::size_t i = 0; i < n; i += kK) {
    RayK<kK> rk = load_rays<kK>(arrays, i);
    typename Kernel::Ray p = Kernel::precompute(rk);
    F best_t(kInf), ng[3] = {zero, zero, zero}, u = zero, v = zero;
    I best_id(-1), best_sub(-1), count(0);
    B hit = splat_mask<kK>(false);
    for (std::size_t m = 0; m < j.count; ++m) {
      const auto& s = prims[m];
      const SphereTestResult<kK> h = test_two_root<Policy>(p, s);
      const B either = h.hit0 | h.hit1;
      if constexpr (Q == Query::kClosest) {
        const F t = select(h.hit0, h.t0, h.t1);
        const B upd = either & (t < best_t);
        if (none(upd)) continue;
        best_t = select(upd, t, best_t);
        best_id = select(upd, I(j.ids[m]), best_id);
        best_sub = select(upd, select(h.hit0, I(0), I(1)), best_sub);
        if constexpr (kWantFields) {
          const SphereFinal<kK> fin = finalize_two_root(p.base, s, t, f);
          if (f & (kFieldNormal | kFieldUV))
            for (int a = 0; a < 3; ++a) ng[a] = select(upd, fin.ng[a], ng[a]);
          if (f & kFieldUV) {
            u = select(upd, fin.u, u);
            v = select(upd, fin.v, v);
          }
        }
        hit = hit | upd;
      } else if constexpr (Q == Query::kAny) {
        hit = hit | either;
        if (all(hit | !rk.valid)) break;
      } else if constexpr (Q == Query::kCount) {
        hit = hit | either;
        count = select(h.hit0, count + I(1), count);
        count = select(h.hit1, count + I(1), count);
      } else {
        if (none(either)) continue;
        hit = hit | either;
        SphereFinal<kK> fin0{}, fin1{};
        if (any(h.hit0)) {
          if constexpr (kWantFields) fin0 = finalize_two_root(p.base, s, h.t0, f);
          emit(*records, h.hit0, i, j.ids[m], 0, h.t0, fin0, f);
        }
        if (any(h.hit1)) {
          if constexpr (kWantFields) fin1 = finalize_two_root(p.base, s, h.t1, f);
          emit(*records, h.hit1, i, j.ids[m], 1, h.t1, fin1, f);
        }
      }
    }
    st.put(out.status, i, select(rk.valid, select(hit, I(kHit), I(kMiss)), I(kInvalid)));
    if constexpr (Q == Query::kClosest) {
      const F t = select(hit, best_t, zero);
      st.put(out.t, i, t);
      st.put(out.id, i, best_id);
      st.put(out.sub, i, best_sub);
      if constexpr (kWantFields) {
        for (int a = 0; a < 3; ++a) st.put(out.ng[a], i, ng[a]);
        st.put(out.u, i, u);
        st.put(out.v, i, v);
      }
    }
    if constexpr (Q == Query::kCount) st.put(out.count, i, count);
  }
  if constexpr (Q == Query::kAll) records->~RecordBuffer();
}

/// Many rays × one sphere or ellipsoid, for the closest, any and count queries: the same results
/// as trace_spheres_mode with one primitive, without the loop over primitives and the running
/// closest hit, so that the packet's work is the kernel's and nothing else.
template <class Policy, class P, Query Q, bool kWantFields, class S>
void trace_one_sphere_mode(const Job<P>& j, S st) {
  static_assert(Q != Query::kAll);
  using Kernel = typename Policy::template Kernel<kK>;
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const Fields f = j.fields;
  const HitOut out = j.out;
  const F zero(0.0f);
  const auto s = broadcast_prim(j.prims[0]);
  const I id(j.ids[0]);
  RayArrays arrays = ray_arrays(rays);
  // The outputs of the first root in the segment, for the packet at ray i.
  [[maybe_unused]] const auto put_nearest = [&](std::size_t i, vbool<kK> valid,
                                                const SphereNearest<kK>& h) ISECT_INLINE_LAMBDA {
    st.put(out.status, i, select(valid, select(h.hit, I(kHit), I(kMiss)), I(kInvalid)));
    if constexpr (Q == Query::kClosest) {
      st.put(out.t, i, select(h.hit, h.t, zero));
      st.put(out.id, i, select(h.hit, id, I(-1)));
      st.put(out.sub, i, select(h.hit, select(h.first, I(0), I(1)), I(-1)));
    }
  };
  // The outputs of both roots' hit masks (the general quadric's box-clipped roots), without
  // normal or (u, v).
  [[maybe_unused]] const auto put_test = [&](std::size_t i, vbool<kK> valid,
                                             const SphereTestResult<kK>& h) ISECT_INLINE_LAMBDA {
    const B hit = h.hit0 | h.hit1;
    st.put(out.status, i, select(valid, select(hit, I(kHit), I(kMiss)), I(kInvalid)));
    if constexpr (Q == Query::kClosest) {
      st.put(out.t, i, select(h.hit0, h.t0, select(h.hit1, h.t1, zero)));
      st.put(out.id, i, select(hit, id, I(-1)));
      st.put(out.sub, i, select(h.hit0, I(0), select(h.hit1, I(1), I(-1))));
    }
    if constexpr (Q == Query::kCount)
      st.put(out.count, i, select(h.hit0, I(1), I(0)) + select(h.hit1, I(1), I(0)));
  };
  std::size_t first = 0;
  if constexpr (SplitRoots<Kernel> && !kWantFields && kK > 1) {
    if constexpr (kSegmentRoots<P>) {
      // sphere.stable, ellipsoid.stable (closest, any): eight packets in two halves, then the
      // two-packet loop below.
      if constexpr (Q != Query::kCount)
        first = in_two_halves<Kernel>(arrays, n, s, [&](std::size_t i, const SphereRayBase<kK>& b, const auto& half) {
          put_nearest(i, b.valid, sphere_nearest<kK>(b, Kernel::second_half(half, s)));
        });
    } else {
      // quadric.stable (closest, any, count): the same, with the box-clipped hits.
      first = in_two_halves<Kernel>(arrays, n, s, [&](std::size_t i, const SphereRayBase<kK>& b, const auto& half) {
        put_test(i, b.valid, Kernel::second_half(half, b, s));
      });
    }
  }
  if constexpr (Q != Query::kCount && kSegmentRoots<P> && !kWantFields && kK > 1) {
    // Two packets at a time, stage by stage: a packet's roots are one long dependency chain (a
    // division, the square root, a second division), and with the other packet's independent
    // stage beside it the core overlaps more of the two. The same bits, packet by packet.
    // (Measured with isect bench: faster for the stable spheres and ellipsoids at K = 16; the
    // same arrangement made the cylinder and cone loops slower, so they keep one packet.)
    for (; first + 2 * kK <= n; first += 2 * kK) {
      RayK<kK> rk0 = load_rays<kK>(arrays, first);
      RayK<kK> rk1 = load_rays<kK>(arrays, first + kK);
      typename Kernel::Ray p0 = Kernel::precompute(rk0);
      typename Kernel::Ray p1 = Kernel::precompute(rk1);
      const SphereRoots<kK> q0 = roots_two_root<Policy>(p0, s);
      const SphereRoots<kK> q1 = roots_two_root<Policy>(p1, s);
      put_nearest(first, rk0.valid, sphere_nearest<kK>(p0.base, q0));
      put_nearest(first + kK, rk1.valid, sphere_nearest<kK>(p1.base, q1));
    }
  }
  for (std::size_t i = first; i < n; i += kK) {
    RayK<kK> rk = load_rays<kK>(arrays, i);
    typename Kernel::Ray p = Kernel::precompute(rk);
    if constexpr (Q != Query::kCount && kSegmentRoots<P>) {
      // Closest and any need only the first root in the segment (sphere_nearest: the same masks
      // and t as the two-root form below).
      const SphereNearest<kK> h = sphere_nearest<kK>(p.base, roots_two_root<Policy>(p, s));
      put_nearest(i, rk.valid, h);
      if constexpr (Q == Query::kClosest) {
        if constexpr (kWantFields) {
          const F t = select(h.hit, h.t, zero);
          const SphereFinal<kK> fin = finalize_two_root(p.base, s, t, f);
          for (int a = 0; a < 3; ++a) st.put(out.ng[a], i, select(h.hit, fin.ng[a], zero));
          st.put(out.u, i, select(h.hit, fin.u, zero));
          st.put(out.v, i, select(h.hit, fin.v, zero));
        }
      }
      continue;
    }
    const SphereTestResult<kK> h = test_two_root<Policy>(p, s);
    const B hit = h.hit0 | h.hit1;
    st.put(out.status, i, select(rk.valid, select(hit, I(kHit), I(kMiss)), I(kInvalid)));
    if constexpr (Q == Query::kClosest) {
      const F t = select(h.hit0, h.t0, select(h.hit1, h.t1, zero));
      st.put(out.t, i, t);
      st.put(out.id, i, select(hit, id, I(-1)));
      st.put(out.sub, i, select(h.hit0, I(0), select(h.hit1, I(1), I(-1))));
      if constexpr (kWantFields) {
        const SphereFinal<kK> fin = finalize_two_root(p.base, s, t, f);
        for (int a = 0; a < 3; ++a) st.put(out.ng[a], i, select(hit, fin.ng[a], zero));
        st.put(out.u, i, select(hit, fin.u, zero));
        st.put(out.v, i, select(hit, fin.v, zero));
      }
    }
    if constexpr (Q == Query::kCount)
      st.put(out.count, i, select(h.hit0, I(1), I(0)) + select(h.hit1, I(1), I(0)));
  }
}

template <class Policy, class P = Sphere>
void trace_spheres(const Job<P>& j) {
  const HitOut& o = j.out;
  if (run_one_prim<kK, true>(j.count, j.query, j.fields, o.stream, o.t && o.id && o.sub,
                            [&]<Query Q, bool kWantFields>(auto st) { trace_one_sphere_mode<Policy, P, Q, kWantFields>(j, st); }))
    return;
  const bool fields = (j.fields & (kFieldNormal | kFieldUV)) != 0;
  const DynamicStores<kK> st{o.stream};
  switch (j.query) {
    case Query::kClosest:
      return fields ? trace_spheres_mode<Policy, P, Query::kClosest, true>(j, st)
                    : trace_spheres_mode<Policy, P, Query::kClosest, false>(j, st);
    case Query::kAny: return trace_spheres_mode<Policy, P, Query::kAny, false>(j, st);
    case Query::kCount: return trace_spheres_mode<Policy, P, Query::kCount, false>(j, st);
    case Query::kAll:
      return fields ? trace_spheres_mode<Policy, P, Query::kAll, true>(j, st)
                    : trace_spheres_mode<Policy, P, Query::kAll, false>(j, st);
  }
}

/// Many rays × M disks or planes for one query mode: one root per primitive (sub 0), primitives
/// in id order (the first of equal t is kept for closest hits).
template <class Policy, class P, Query Q, bool kWantFields, class S>
void trace_planar_mode(const Job<P>& j, S st) {
  using Kernel = typename Policy::template Kernel<kK>;
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const Fields f = j.fields;
  const HitOut out = j.out;
  const F zero(0.0f);
  [[maybe_unused]] RecordBuffer* records = nullptr;
  [[maybe_unused]] alignas(64) unsigned char record_space[sizeof(RecordBuffer)];
  if constexpr (Q == Query::kAll) records = new (record_space) RecordBuffer(j.sink);
  Broadcasts<P> prims(j);
  RayArrays arrays = ray_arrays(rays);
  for (std::size_t i = 0; i < n; i += kK) {
    RayK<kK> rk = load_rays<kK>(arrays, i);
    typename Kernel::Ray p = Kernel::precompute(rk);
    F best_t(kInf), ng[3] = {zero, zero, zero}, u = zero, v = zero;
    I best_id(-1), count(0);
    B hit = splat_mask<kK>(false);
    for (std::size_t m = 0; m < j.count; ++m) {
      const PlanarK<kK>& s = prims[m];
      const PlanarTestResult<kK> h = Kernel::test(p, s);
      if constexpr (Q == Query::kClosest) {
        const B upd = h.hit & (h.t < best_t);
        if (none(upd)) continue;
        best_t = select(upd, h.t, best_t);
        best_id = select(upd, I(j.ids[m]), best_id);
        if constexpr (kWantFields) {
          const PlanarFinal<kK> fin = planar_finalize<kK, Policy::kDisk>(p.base, s, h.t, f);
          for (int a = 0; a < 3; ++a) ng[a] = select(upd, fin.ng[a], ng[a]);
          u = select(upd, fin.u, u);
          v = select(upd, fin.v, v);
        }
        hit = hit | upd;
      } else if constexpr (Q == Query::kAny) {
        hit = hit | h.hit;
        if (all(hit | !rk.valid)) break;
      } else if constexpr (Q == Query::kCount) {
        hit = hit | h.hit;
        count = select(h.hit, count + I(1), count);
      } else {
        if (none(h.hit)) continue;
        hit = hit | h.hit;
        PlanarFinal<kK> fin{};
        if constexpr (kWantFields) fin = planar_finalize<kK, Policy::kDisk>(p.base, s, h.t, f);
        emit(*records, h.hit, i, j.ids[m], 0, h.t, fin, f);
      }
    }
    st.put(out.status, i, select(rk.valid, select(hit, I(kHit), I(kMiss)), I(kInvalid)));
    if constexpr (Q == Query::kClosest) {
      const F t = select(hit, best_t, zero);
      st.put(out.t, i, t);
      st.put(out.id, i, best_id);
      st.put(out.sub, i, select(hit, I(0), I(-1)));
      if constexpr (kWantFields) {
        for (int a = 0; a < 3; ++a) st.put(out.ng[a], i, ng[a]);
        st.put(out.u, i, u);
        st.put(out.v, i, v);
      }
    }
    if constexpr (Q == Query::kCount) st.put(out.count, i, count);
  }
  if constexpr (Q == Query::kAll) records->~RecordBuffer();
}

/// Many rays × one disk or plane, for the closest, any and count queries: the same results as
/// trace_planar_mode with one primitive, without the running closest hit and its branch.
template <class Policy, class P, Query Q, bool kWantFields, class S>
void trace_one_planar_mode(const Job<P>& j, S st) {
  static_assert(Q != Query::kAll);
  using Kernel = typename Policy::template Kernel<kK>;
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const Fields f = j.fields;
  const HitOut out = j.out;
  const F zero(0.0f);
  const PlanarK<kK> s = broadcast_prim(j.prims[0]);
  // A kernel that derives per-primitive state for its test (prepare(): the stable kernels' double
  // widening) does so once, here, not in every packet; the bits are the same.
  constexpr bool kPrepared = requires { Kernel::prepare(s); };
  const auto prepared = [&] {
    if constexpr (kPrepared) return Kernel::prepare(s);
    else return s;
  }();
  const I id(j.ids[0]);
  RayArrays arrays = ray_arrays(rays);
  // The outputs but the optional fields, for the packet at ray i.
  const auto put_hit = [&](std::size_t i, vbool<kK> valid, const PlanarTestResult<kK>& h) ISECT_INLINE_LAMBDA {
    st.put(out.status, i, select(valid, select(h.hit, I(kHit), I(kMiss)), I(kInvalid)));
    if constexpr (Q == Query::kClosest) {
      st.put(out.t, i, select(h.hit, h.t, zero));
      st.put(out.id, i, select(h.hit, id, I(-1)));
      st.put(out.sub, i, select(h.hit, I(0), I(-1)));
    }
    if constexpr (Q == Query::kCount) st.put(out.count, i, select(h.hit, I(1), I(0)));
  };
  std::size_t first = 0;
  if constexpr (Policy::kDisk && kPrepared && !kWantFields && kK > 1) {
    // Two packets at a time, stage by stage, as in trace_one_sphere_mode: faster for disk.stable,
    // whose test is a long chain in double; no gain for planes, and disk.fast was slower (K = 4, 8).
    for (; first + 2 * kK <= n; first += 2 * kK) {
      RayK<kK> rk0 = load_rays<kK>(arrays, first);
      RayK<kK> rk1 = load_rays<kK>(arrays, first + kK);
      typename Kernel::Ray p0 = Kernel::precompute(rk0);
      typename Kernel::Ray p1 = Kernel::precompute(rk1);
      const PlanarTestResult<kK> h0 = Kernel::test(p0, prepared);
      const PlanarTestResult<kK> h1 = Kernel::test(p1, prepared);
      put_hit(first, rk0.valid, h0);
      put_hit(first + kK, rk1.valid, h1);
    }
  }
  for (std::size_t i = first; i < n; i += kK) {
    RayK<kK> rk = load_rays<kK>(arrays, i);
    typename Kernel::Ray p = Kernel::precompute(rk);
    const PlanarTestResult<kK> h = Kernel::test(p, prepared);
    put_hit(i, rk.valid, h);
    if constexpr (Q == Query::kClosest) {
      if constexpr (kWantFields) {
        const PlanarFinal<kK> fin = planar_finalize<kK, Policy::kDisk>(p.base, s, h.t, f);
        for (int a = 0; a < 3; ++a) st.put(out.ng[a], i, select(h.hit, fin.ng[a], zero));
        st.put(out.u, i, select(h.hit, fin.u, zero));
        st.put(out.v, i, select(h.hit, fin.v, zero));
      }
    }
  }
}

template <class Policy, class P>
void trace_planar(const Job<P>& j) {
  const HitOut& o = j.out;
  if (run_one_prim<kK, true>(j.count, j.query, j.fields, o.stream, o.t && o.id && o.sub,
                            [&]<Query Q, bool kWantFields>(auto st) { trace_one_planar_mode<Policy, P, Q, kWantFields>(j, st); }))
    return;
  const bool fields = (j.fields & (kFieldNormal | kFieldUV)) != 0;
  const DynamicStores<kK> st{o.stream};
  switch (j.query) {
    case Query::kClosest:
      return fields ? trace_planar_mode<Policy, P, Query::kClosest, true>(j, st)
                    : trace_planar_mode<Policy, P, Query::kClosest, false>(j, st);
    case Query::kAny: return trace_planar_mode<Policy, P, Query::kAny, false>(j, st);
    case Query::kCount: return trace_planar_mode<Policy, P, Query::kCount, false>(j, st);
    case Query::kAll:
      return fields ? trace_planar_mode<Policy, P, Query::kAll, true>(j, st)
                    : trace_planar_mode<Policy, P, Query::kAll, false>(j, st);
  }
}

/// The fields of the shapes around an axis (cylinders, cones).
ISECT_INLINE CylinderFinal<kK> finalize_axial(const SphereRayBase<kK>& r, const CylinderK<kK>& s, F t, int piece,
                                              Fields f) {
  return cylinder_finalize<kK>(r, s, t, piece, f);
}
ISECT_INLINE CylinderFinal<kK> finalize_axial(const SphereRayBase<kK>& r, const ConeK<kK>& s, F t, int piece, Fields f) {
  return cone_finalize<kK>(r, s, t, piece, f);
}

/// Many rays × M cylinders or cones for one query mode: up to four pieces per primitive (sub 0, 1
/// side roots, 2, 3 caps), primitives in id order and pieces in sub order, the first of equal t
/// kept for closest hits.
template <class Policy, class P, Query Q, bool kWantFields, class S>
void trace_cylinders_mode(const Job<P>& j, S st) {
  using Kernel = typename Policy::template Kernel<kK>;
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const Fields f = j.fields;
  const HitOut out = j.out;
  const F zero(0.0f);
  [[maybe_unused]] RecordBuffer* records = nullptr;
  [[maybe_unused]] alignas(64) unsigned char record_space[sizeof(RecordBuffer)];
  if constexpr (Q == Query::kAll) records = new (record_space) RecordBuffer(j.sink);
  Broadcasts<P> prims(j);
  RayArrays arrays = ray_arrays(rays);
  for (std::size_t i = 0; i < n; i += kK) {
    RayK<kK> rk = load_rays<kK>(arrays, i);
    typename Kernel::Ray p = Kernel::precompute(rk);
    F best_t(kInf), ng[3] = {zero, zero, zero}, u = zero, v = zero;
    I best_id(-1), best_sub(-1), count(0);
    B hit = splat_mask<kK>(false);
    for (std::size_t m = 0; m < j.count; ++m) {
      const auto& s = prims[m];
      const CylinderTestResult<kK> h = Kernel::test(p, s);
      for (int piece = 0; piece < kCylPieces; ++piece) {
        const B hp = h.hit[piece];
        if (none(hp)) continue;
        if constexpr (Q == Query::kClosest) {
          const B upd = hp & (h.t[piece] < best_t);
          if (none(upd)) continue;
          best_t = select(upd, h.t[piece], best_t);
          best_id = select(upd, I(j.ids[m]), best_id);
          best_sub = select(upd, I(piece), best_sub);
          if constexpr (kWantFields) {
            const CylinderFinal<kK> fin = finalize_axial(p.base, s, h.t[piece], piece, f);
            for (int a = 0; a < 3; ++a) ng[a] = select(upd, fin.ng[a], ng[a]);
            u = select(upd, fin.u, u);
            v = select(upd, fin.v, v);
          }
          hit = hit | upd;
        } else if constexpr (Q == Query::kAny) {
          hit = hit | hp;
        } else if constexpr (Q == Query::kCount) {
          hit = hit | hp;
          count = select(hp, count + I(1), count);
        } else {
          hit = hit | hp;
          CylinderFinal<kK> fin{};
          if constexpr (kWantFields) fin = finalize_axial(p.base, s, h.t[piece], piece, f);
          emit(*records, hp, i, j.ids[m], piece, h.t[piece], fin, f);
        }
      }
      if constexpr (Q == Query::kAny)
        if (all(hit | !rk.valid)) break;
    }
    st.put(out.status, i, select(rk.valid, select(hit, I(kHit), I(kMiss)), I(kInvalid)));
    if constexpr (Q == Query::kClosest) {
      const F t = select(hit, best_t, zero);
      st.put(out.t, i, t);
      st.put(out.id, i, best_id);
      st.put(out.sub, i, best_sub);
      if constexpr (kWantFields) {
        for (int a = 0; a < 3; ++a) st.put(out.ng[a], i, ng[a]);
        st.put(out.u, i, u);
        st.put(out.v, i, v);
      }
    }
    if constexpr (Q == Query::kCount) st.put(out.count, i, count);
  }
  if constexpr (Q == Query::kAll) records->~RecordBuffer();
}

/// Many rays × one cylinder or cone, for the closest query without normal or (u, v), any and count:
/// the same results as trace_cylinders_mode with one primitive, without its branches on which
/// pieces a packet hits (with rays in every direction they go either way from packet to packet).
/// Pieces in sub order and a strict t < best keep the first of equal t, as there.
template <class Policy, class P, Query Q, class S>
void trace_one_cylinder_mode(const Job<P>& j, S st) {
  static_assert(Q != Query::kAll);
  using Kernel = typename Policy::template Kernel<kK>;
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const HitOut out = j.out;
  const F zero(0.0f);
  const auto s = broadcast_prim(j.prims[0]);
  const I id(j.ids[0]);
  RayArrays arrays = ray_arrays(rays);
  const auto put = [&](std::size_t i, vbool<kK> valid, const CylinderTestResult<kK>& h) ISECT_INLINE_LAMBDA {
    F best_t(kInf);
    I best_sub(-1), count(0);
    B hit = splat_mask<kK>(false);
    for (int piece = 0; piece < kCylPieces; ++piece) {
      const B hp = h.hit[piece];
      if constexpr (Q == Query::kClosest) {
        const B upd = hp & (h.t[piece] < best_t);
        best_t = select(upd, h.t[piece], best_t);
        best_sub = select(upd, I(piece), best_sub);
      } else if constexpr (Q == Query::kCount) {
        count = select(hp, count + I(1), count);
      }
      hit = hit | hp;
    }
    st.put(out.status, i, select(valid, select(hit, I(kHit), I(kMiss)), I(kInvalid)));
    if constexpr (Q == Query::kClosest) {
      const F t = select(hit, best_t, zero);
      st.put(out.t, i, t);
      st.put(out.id, i, select(hit, id, I(-1)));
      st.put(out.sub, i, best_sub);
    }
    if constexpr (Q == Query::kCount) st.put(out.count, i, count);
  };
  std::size_t first = 0;
  if constexpr (SplitRoots<Kernel> && kK > 1) {
    // cylinder.stable: eight packets in two halves (the caps in the first), then the loop below.
    // (cone.stable in two halves was slower at avx512 and no faster at avx2, so it has none.)
    first = in_two_halves<Kernel>(arrays, n, s, [&](std::size_t i, const SphereRayBase<kK>& b, const auto& half) {
      put(i, b.valid, Kernel::second_half(half, b, s));
    });
  }
  for (std::size_t i = first; i < n; i += kK) {
    RayK<kK> rk = load_rays<kK>(arrays, i);
    typename Kernel::Ray p = Kernel::precompute(rk);
    put(i, rk.valid, Kernel::test(p, s));
  }
}


template <class Policy, class P>
void trace_cylinders(const Job<P>& j) {
  const HitOut& o = j.out;
  if (run_one_prim<kK, false>(j.count, j.query, j.fields, o.stream, o.t && o.id && o.sub,
                            [&]<Query Q, bool kWantFields>(auto st) { trace_one_cylinder_mode<Policy, P, Q>(j, st); }))
    return;
  const bool fields = (j.fields & (kFieldNormal | kFieldUV)) != 0;
  const DynamicStores<kK> st{o.stream};
  switch (j.query) {
    case Query::kClosest:
      return fields ? trace_cylinders_mode<Policy, P, Query::kClosest, true>(j, st)
                    : trace_cylinders_mode<Policy, P, Query::kClosest, false>(j, st);
    case Query::kAny: return trace_cylinders_mode<Policy, P, Query::kAny, false>(j, st);
    case Query::kCount: return trace_cylinders_mode<Policy, P, Query::kCount, false>(j, st);
    case Query::kAll:
      return fields ? trace_cylinders_mode<Policy, P, Query::kAll, true>(j, st)
                    : trace_cylinders_mode<Policy, P, Query::kAll, false>(j, st);
  }
}

// In SphereVariant, PlanarVariant, CylinderVariant, EllipsoidVariant, ConeVariant and QuadricVariant order (quadric_jobs.h).
constexpr QuadricKernelTable kTable{
    {trace_spheres<SphereNaive>, trace_spheres<SphereStable>, trace_spheres<SphereDouble>},
    {trace_planar<DiskFast, Disk>, trace_planar<DiskStable, Disk>},
    {trace_planar<PlaneFast, Plane>, trace_planar<PlaneStable, Plane>},
    {trace_cylinders<CylinderFast, Cylinder>, trace_cylinders<CylinderStable, Cylinder>},
    {trace_spheres<EllipsoidFast, Ellipsoid>, trace_spheres<EllipsoidStable, Ellipsoid>},
    {trace_cylinders<ConeFast, Cone>, trace_cylinders<ConeStable, Cone>},
    {trace_spheres<QuadricFast, Quadric>, trace_spheres<QuadricStable, Quadric>},
};

}  // namespace

template <>
const QuadricKernelTable& quadric_kernel_table<ISECT_TARGET_ISA>() {
  return kTable;
}

}  // namespace isect::detail
