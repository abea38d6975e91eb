// The triangle family (triangle.moller, .pluecker, .watertight, .baldwin_weber, .moller_double and
// the quad.* variants built on them) at one ISA. Compiled once per ISA with ISECT_TARGET_ISA = 0…3
// and that ISA's flags (kernels/CMakeLists.txt).
#include <cstring>
#include <new>
#include <type_traits>

#include "jobs.h"
#include "store_out.h"
#include "isect/quad.h"
#include "isect/triangle.h"
#include "isect/triangle_block.h"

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

/// The variants whose one-primitive closest loop takes two packets at a time (trace_prims_mode):
/// those it made faster. Plücker and Baldwin–Weber were a little slower so, and keep one packet.
template <class Policy>
inline constexpr bool kTwoPacketPolicy = std::is_same_v<Policy, TriangleMoller> || std::is_same_v<Policy, TriangleMollerDouble> ||
                                    std::is_same_v<Policy, TriangleWatertight>;

template <class Policy>
struct TriangleAdapter {
  static constexpr bool kTwoPackets = kTwoPacketPolicy<Policy>;
  using Prim = Triangle;
  using Kernel = typename Policy::template Kernel<kK>;
  using Pre = typename Kernel::Ray;
  using Shape = typename Kernel::Shape;
  using Test = TriangleTestResult<Policy, kK>;
  static ISECT_INLINE Pre pre(const RayK<kK>& r) { return Kernel::precompute(r); }
  static ISECT_INLINE Shape shape(const Job<Triangle>& j, std::size_t m) {
    if constexpr (Policy::kPrecomputed) return broadcast_baldwin_weber<kK>(j.bw[m]);
    else return kernel_shape<Kernel>(broadcast_triangle<kK>(j.prims[m]));
  }
  template <TDivision kDivision>
  static ISECT_INLINE Test test(const Pre& p, const Shape& s) { return triangle_test<Policy, kK, kDivision>(p, s); }
  static ISECT_INLINE TriangleFinal<kK> finalize(const Pre& p, const Shape& s, const Test& h, Fields f) {
    return triangle_finalize<Policy, kK>(p, s, h, f);
  }
};

template <class Policy>
struct QuadAdapter {
  static constexpr bool kTwoPackets = kTwoPacketPolicy<Policy>;
  using Prim = Quad;
  using Kernel = typename Policy::template Kernel<kK>;
  using Pre = typename Kernel::Ray;
  using Shape = QuadShape<Policy, kK>;
  using Test = QuadTestResult<Policy, kK>;
  static ISECT_INLINE Pre pre(const RayK<kK>& r) { return Kernel::precompute(r); }
  static ISECT_INLINE Shape shape(const Job<Quad>& j, std::size_t m) {
    if constexpr (Policy::kPrecomputed) return quad_shape_baldwin_weber<kK>(j.bw[2 * m], j.bw[2 * m + 1]);
    else return quad_shape<Policy, kK>(j.prims[m], j.halves[m]);
  }
  template <TDivision kDivision>
  static ISECT_INLINE Test test(const Pre& p, const Shape& s) { return quad_test<Policy, kK, kDivision>(p, s); }
  static ISECT_INLINE TriangleFinal<kK> finalize(const Pre& p, const Shape& s, const Test& h, Fields f) {
    return quad_finalize<Policy, kK>(p, s, h, f);
  }
};

/// Many rays × M triangles or quads for one query mode; the mode and whether normal/uv are wanted
/// are template parameters so each combination compiles to its own loop. The primitives are in
/// (id, sub) order, so keeping the first of equal t gives the tie rule of closest hits.
/// kSingle (exactly one primitive): its shape is read once, before the ray loop, so that it stays
/// in registers and the kernel's per-primitive arithmetic (edges, …) is hoisted out of the loop;
/// read inside it, every output store may alias the primitive and forces a reload. The results are
/// the same bits: the closest merge of one candidate keeps exactly its hits.
template <class A, Query Q, bool kWantFields, bool kSingle, class S>
void trace_prims_mode(const Job<typename A::Prim>& j, S st) {
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const Fields f = j.fields;
  const HitOut out = j.out;
  const std::int32_t* ids = j.ids;
  const std::int32_t* subs = j.subs;
  const std::size_t count_m = kSingle ? 1 : j.count;
  [[maybe_unused]] typename A::Shape single{}, current{};
  [[maybe_unused]] I single_id(-1), single_sub(-1);
  if constexpr (kSingle) {
    single = A::shape(j, 0);
    single_id = I(ids[0]);
    single_sub = I(subs ? subs[0] : -1);
  }
  // The shape of primitive m. One triangle: a copy per packet, which GCC keeps in registers (read
  // through a reference, it reloads the shape from the stack in every packet). One quad: by
  // reference; its shape holds both halves' state (over a kilobyte at K = 16) and a copy was a
  // block copy (rep movs) in every packet. Several primitives: built in place (a prvalue
  // initializing `current` directly, no copy).
  auto shape_of = [&](std::size_t m) -> decltype(auto) {
    if constexpr (kSingle && std::is_same_v<typename A::Prim, Triangle>) return typename A::Shape(single);
    else if constexpr (kSingle) return static_cast<const typename A::Shape&>(single);
    else return *::new (static_cast<void*>(&current)) typename A::Shape(A::shape(j, m));
  };
  const F zero(0.0f);
  [[maybe_unused]] RecordBuffer* records = nullptr;
  [[maybe_unused]] alignas(64) unsigned char record_space[sizeof(RecordBuffer)];
  if constexpr (Q == Query::kAll) records = new (record_space) RecordBuffer(j.sink);
  RayArrays arrays = ray_arrays(rays);
  std::size_t first = 0;
  if constexpr (kSingle && Q == Query::kClosest && !kWantFields && A::kTwoPackets && kK > 1) {
    // One primitive, closest without normal or (u, v): two packets at a time, stage by stage, as
    // in the one-sphere loop (quadric_isa.cpp); the outputs are those of the loop below.
    const auto put_hit = [&](std::size_t i, vbool<kK> valid, const typename A::Test& h) ISECT_INLINE_LAMBDA {
      st.put(out.status, i, select(valid, select(h.hit, I(kHit), I(kMiss)), I(kInvalid)));
      st.put(out.t, i, select(h.hit, h.t, zero));
      st.put(out.id, i, select(h.hit, single_id, I(-1)));
      st.put(out.sub, i, select(h.hit, single_sub, I(-1)));
    };
    for (; first + 2 * kK <= n; first += 2 * kK) {
      RayK<kK> r0 = load_rays<kK>(arrays, first);
      RayK<kK> r1 = load_rays<kK>(arrays, first + kK);
      typename A::Pre p0 = A::pre(r0);
      typename A::Pre p1 = A::pre(r1);
      const typename A::Shape& s = shape_of(0);
      const typename A::Test h0 = A::template test<TDivision::kAlways>(p0, s);
      const typename A::Test h1 = A::template test<TDivision::kAlways>(p1, s);
      put_hit(first, r0.valid, h0);
      put_hit(first + kK, r1.valid, h1);
    }
  }
  for (std::size_t i = first; i < n; i += kK) {
    RayK<kK> r = load_rays<kK>(arrays, i);
    typename A::Pre p = A::pre(r);
    F best_t(kInf), ng[3] = {zero, zero, zero}, u = zero, v = zero;
    I best_id(-1), best_sub(-1), count(0);
    B hit = splat_mask<kK>(false);
    for (std::size_t m = 0; m < count_m; ++m) {
      const typename A::Shape& s = shape_of(m);
      // One primitive: t beside the test (triangle.h TDivision).
      const typename A::Test h = A::template test<kSingle ? TDivision::kAlways : TDivision::kWhenAnyHit>(p, s);
      if constexpr (Q == Query::kClosest && kSingle) {
        // One candidate: its hits are the answer (h.t < +inf holds for every hit); no merge.
        best_t = h.t;
        best_id = select(h.hit, single_id, best_id);
        best_sub = select(h.hit, single_sub, best_sub);
        if constexpr (kWantFields) {
          if (any(h.hit)) {
            const TriangleFinal<kK> fin = A::finalize(p, s, h, f);
            if (f & kFieldNormal)
              for (int a = 0; a < 3; ++a) ng[a] = select(h.hit, fin.ng[a], zero);
            if (f & kFieldUV) {
              u = select(h.hit, fin.u, zero);
              v = select(h.hit, fin.v, zero);
            }
          }
        }
        hit = h.hit;
      } else if constexpr (Q == Query::kClosest) {
        const B upd = h.hit & (h.t < best_t);
        if (none(upd)) continue;
        best_t = select(upd, h.t, best_t);
        best_id = select(upd, I(ids[m]), best_id);
        best_sub = select(upd, I(subs ? subs[m] : -1), best_sub);
        if constexpr (kWantFields) {
          const TriangleFinal<kK> fin = A::finalize(p, s, h, f);
          if (f & kFieldNormal)
            for (int a = 0; a < 3; ++a) ng[a] = select(upd, fin.ng[a], ng[a]);
          if (f & kFieldUV) {
            u = select(upd, fin.u, u);
            v = select(upd, fin.v, v);
          }
        }
        hit = hit | upd;
      } else if constexpr (Q == Query::kAny) {
        hit = hit | h.hit;
        if (all(hit | !r.valid)) break;
      } else if constexpr (Q == Query::kCount) {
        hit = hit | h.hit;
        count = select(h.hit, count + I(1), count);
      } else {
        if (none(h.hit)) continue;
        hit = hit | h.hit;
        TriangleFinal<kK> fin{};
        if constexpr (kWantFields) fin = A::finalize(p, s, h, f);
        std::uint32_t bits = movemask(h.hit);
        while (bits) {
          const int lane = __builtin_ctz(bits);
          bits &= bits - 1;
          HitRecord rec;
          rec.ray = static_cast<std::uint32_t>(i + lane);
          rec.id = ids[m];
          rec.sub = subs ? subs[m] : -1;
          rec.t = extract(h.t, lane);
          rec.t_exit = rec.t;
          if (f & kFieldNormal) rec.ng = glm::vec3(extract(fin.ng[0], lane), extract(fin.ng[1], lane), extract(fin.ng[2], lane));
          if (f & kFieldUV) {
            rec.u = extract(fin.u, lane);
            rec.v = extract(fin.v, lane);
          }
          records->push(rec);
        }
      }
    }
    st.put(out.status, i, select(r.valid, select(hit, I(kHit), I(kMiss)), I(kInvalid)));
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

/// Many rays × M primitives of one type, in every query mode. One primitive: the kSingle loops
/// with the stores fixed for the trace (store_out.h); surfaces have no t_exit array (hit.h).
template <class A>
void trace_prims(const Job<typename A::Prim>& j) {
  const bool fields = (j.fields & (kFieldNormal | kFieldUV)) != 0;
  const HitOut& o = j.out;
  const bool stream = o.stream;
  if (run_one_prim<kK, true>(j.count, j.query, j.fields, stream, o.t && o.id && o.sub,
                             [&]<Query Q, bool kWantFields>(auto st) { trace_prims_mode<A, Q, kWantFields, true>(j, st); }))
    return;
  const DynamicStores<kK> st{stream};
  switch (j.query) {
    case Query::kClosest:
      return fields ? trace_prims_mode<A, Query::kClosest, true, false>(j, st)
                    : trace_prims_mode<A, Query::kClosest, false, false>(j, st);
    case Query::kAny: return trace_prims_mode<A, Query::kAny, false, false>(j, st);
    case Query::kCount: return trace_prims_mode<A, Query::kCount, false, false>(j, st);
    case Query::kAll:
      return fields ? trace_prims_mode<A, Query::kAll, true, false>(j, st)
                    : trace_prims_mode<A, Query::kAll, false, false>(j, st);
  }
}

template <class Policy>
void trace_triangles(const Job<Triangle>& j) {
  trace_prims<TriangleAdapter<Policy>>(j);
}
template <class Policy>
void trace_quads(const Job<Quad>& j) {
  trace_prims<QuadAdapter<Policy>>(j);
}
template <class Policy>
void block(const Ray& r, const TriangleBlockView& b, float* t, std::uint32_t* w) {
  intersect_triangle_block<Policy, kK>(r, b, t, w);
}

// In TriangleVariant order (jobs.h).
constexpr TriangleKernelTable kTable{
    {trace_triangles<TriangleMoller>, trace_triangles<TrianglePluecker>, trace_triangles<TriangleWatertight>,
     trace_triangles<TriangleBaldwinWeber>, trace_triangles<TriangleMollerDouble>},
    {trace_quads<TriangleMoller>, trace_quads<TrianglePluecker>, trace_quads<TriangleWatertight>,
     trace_quads<TriangleBaldwinWeber>, trace_quads<TriangleMollerDouble>},
    {block<TriangleMoller>, block<TrianglePluecker>, block<TriangleWatertight>, block<TriangleBaldwinWeber>,
     block<TriangleMollerDouble>},
};

}  // namespace

template <>
const TriangleKernelTable& triangle_kernel_table<ISECT_TARGET_ISA>() {
  return kTable;
}

}  // namespace isect::detail
