// The box family (box.slab, box.slab_robust, obb.slab, obb.slab_robust, grid.dda) at one ISA.
// Compiled once per ISA with ISECT_TARGET_ISA = 0…3 and that ISA's flags (kernels/CMakeLists.txt).
#include <cstring>
#include <new>
#include <type_traits>

#include "jobs.h"
#include "store_out.h"
#include "isect/box.h"
#include "isect/box_block.h"
#include "isect/grid.h"
#include "isect/obb.h"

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
  // Raw storage: constructing 512 records on every call would cost more than a small trace.
  alignas(HitRecord) unsigned char storage_[kCap * sizeof(HitRecord)];
  std::size_t n_ = 0;
};

template <class Policy>
struct BoxAdapter {
  using Prim = Box;
  using Pre = BoxRay<Policy, kK>;
  using Shape = BoxK<kK>;
  using Test = BoxTestResult<kK>;
  static Pre pre(const RayK<kK>& r) { return precompute_box<Policy, kK>(r); }
  static Shape shape(const Box& b) { return broadcast_box<kK>(b); }
  static Test test(const Pre& p, const RayK<kK>&, const Shape& s) {
    // Jobs hold non-degenerate boxes only (dispatch.cpp prepare()), so the fast test may use the
    // cheaper finite-box form.
    if constexpr (std::is_same_v<Policy, BoxFast>) return box_test_finite<kK>(p, s);
    else return box_test<Policy, kK>(p, s);
  }
  static BoxFinal<kK> finalize(const Pre& p, const RayK<kK>&, const Shape& s, const Test& h, Fields f) {
    return box_finalize<Policy, kK>(p, s, h, f);
  }
};

template <class Policy>
struct ObbAdapter {
  using Prim = Obb;
  struct Pre {};
  using Shape = ObbK<kK>;
  using Test = ObbTestResult<kK>;
  static Pre pre(const RayK<kK>&) { return {}; }
  static Shape shape(const Obb& b) { return broadcast_obb<kK>(b); }
  static Test test(const Pre&, const RayK<kK>& r, const Shape& s) { return obb_test<Policy, kK>(r, s); }
  static BoxFinal<kK> finalize(const Pre&, const RayK<kK>& r, const Shape& s, const Test& h, Fields f) {
    return obb_finalize<Policy, kK>(r, s, h, f);
  }
};

/// Many rays × M primitives of one type for one query mode; the mode and whether normal/uv are
/// wanted are template parameters so each combination compiles to its own lean loop.
template <class A, Query Q, bool kWantFields, class S>
void trace_prims_mode(const Job<typename A::Prim>& j, S st) {
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const Fields f = j.fields;
  const detail::HitOut out = j.out;
  const typename A::Prim* prims = j.prims;
  const std::int32_t* ids = j.ids;
  const std::size_t count_m = j.count;
  const F zero(0.0f);
  [[maybe_unused]] RecordBuffer* records = nullptr;
  [[maybe_unused]] alignas(64) unsigned char record_space[sizeof(RecordBuffer)];
  if constexpr (Q == Query::kAll) records = new (record_space) RecordBuffer(j.sink);
  RayArrays arrays = ray_arrays(rays);
  for (std::size_t i = 0; i < n; i += kK) {
    RayK<kK> r = load_rays<kK>(arrays, i);
    typename A::Pre p = A::pre(r);
    F best_t(kInf), best_exit(0.0f), ng[3] = {zero, zero, zero}, u = zero, v = zero;
    I best_id(-1), count(0);
    B hit = splat_mask<kK>(false);
    for (std::size_t m = 0; m < count_m; ++m) {
      const typename A::Shape s = A::shape(prims[m]);
      const typename A::Test h = A::test(p, r, s);
      if constexpr (Q == Query::kClosest) {
        const B upd = h.hit & (h.t < best_t);
        if (none(upd)) continue;
        best_t = select(upd, h.t, best_t);
        best_exit = select(upd, h.t_exit, best_exit);
        best_id = select(upd, I(ids[m]), best_id);
        if constexpr (kWantFields) {
          const BoxFinal<kK> fin = A::finalize(p, r, s, h, f);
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
        BoxFinal<kK> fin{};
        if constexpr (kWantFields) fin = A::finalize(p, r, s, h, f);
        std::uint32_t bits = movemask(h.hit);
        while (bits) {
          const int lane = __builtin_ctz(bits);
          bits &= bits - 1;
          HitRecord rec;
          rec.ray = static_cast<std::uint32_t>(i + lane);
          rec.id = ids[m];
          rec.t = extract(h.t, lane);
          rec.t_exit = extract(h.t_exit, lane);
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
      st.put(out.t, i, select(hit, best_t, zero));
      st.put(out.t_exit, i, select(hit, best_exit, zero));
      st.put(out.id, i, best_id);
      st.put(out.sub, i, I(-1));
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

/// Many rays × one box or OBB, for the closest, any and count queries: the results of
/// trace_prims_mode with one primitive (its hits are the answer; no merge), without the loop over
/// primitives, the shape read once before the ray loop and the stores fixed for the trace.
template <class A, Query Q, bool kWantFields, class S>
void trace_one_prim_mode(const Job<typename A::Prim>& j, S st) {
  static_assert(Q != Query::kAll);
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const Fields f = j.fields;
  const detail::HitOut out = j.out;
  const typename A::Shape s = A::shape(j.prims[0]);
  const I id(j.ids[0]);
  const F zero(0.0f);
  RayArrays arrays = ray_arrays(rays);
  for (std::size_t i = 0; i < n; i += kK) {
    RayK<kK> r = load_rays<kK>(arrays, i);
    typename A::Pre p = A::pre(r);
    const typename A::Test h = A::test(p, r, s);
    st.put(out.status, i, select(r.valid, select(h.hit, I(kHit), I(kMiss)), I(kInvalid)));
    if constexpr (Q == Query::kClosest) {
      st.put(out.t, i, select(h.hit, h.t, zero));
      st.put(out.t_exit, i, select(h.hit, h.t_exit, zero));
      st.put(out.id, i, select(h.hit, id, I(-1)));
      st.put(out.sub, i, I(-1));
      if constexpr (kWantFields) {
        const BoxFinal<kK> fin = A::finalize(p, r, s, h, f);
        if (f & kFieldNormal)
          for (int a = 0; a < 3; ++a) st.put(out.ng[a], i, select(h.hit, fin.ng[a], zero));
        if (f & kFieldUV) {
          st.put(out.u, i, select(h.hit, fin.u, zero));
          st.put(out.v, i, select(h.hit, fin.v, zero));
        }
      }
    }
    if constexpr (Q == Query::kCount) st.put(out.count, i, select(h.hit, I(1), I(0)));
  }
}

/// Many rays × M primitives of one type, in every query mode.
template <class A>
void trace_prims(const Job<typename A::Prim>& j) {
  const bool fields = (j.fields & (kFieldNormal | kFieldUV)) != 0;
  const HitOut& o = j.out;
  // Box jobs have t_exit wherever they have t, and sub wherever id.
  if (run_one_prim<kK, true>(j.count, j.query, j.fields, o.stream, o.t && o.t_exit && o.id && o.sub,
                             [&]<Query Q, bool kWantFields>(auto st) { trace_one_prim_mode<A, Q, kWantFields>(j, st); }))
    return;
  const DynamicStores<kK> st{o.stream};
  switch (j.query) {
    case Query::kClosest:
      return fields ? trace_prims_mode<A, Query::kClosest, true>(j, st) : trace_prims_mode<A, Query::kClosest, false>(j, st);
    case Query::kAny: return trace_prims_mode<A, Query::kAny, false>(j, st);
    case Query::kCount: return trace_prims_mode<A, Query::kCount, false>(j, st);
    case Query::kAll:
      return fields ? trace_prims_mode<A, Query::kAll, true>(j, st) : trace_prims_mode<A, Query::kAll, false>(j, st);
  }
}

/// Rays i … i+K−1 (r) × every grid of the job: one packet of trace_grids_mode.
template <Query Q, bool kWantFields, class S>
ISECT_INLINE void trace_grids_packet(const Job<Grid>& j, const RayK<kK>& r, std::size_t i, S st,
                                     [[maybe_unused]] RecordBuffer* records) {
  const Fields f = j.fields;
  const detail::HitOut out = j.out;
  const F zero(0.0f);
  F best_t(kInf), best_exit(0.0f), ng[3] = {zero, zero, zero};
  I best_id(-1), best_cell(-1), count(0);
  B hit = splat_mask<kK>(false);
  for (std::size_t m = 0; m < j.count; ++m) {
    if constexpr (Q == Query::kAny) {
      hit = hit | grid_touched<kK>(r, j.prims[m]);
      if (all(hit | !r.valid)) break;
      continue;
    }
    const I id(j.ids[m]);
    grid_walk<kK>(r, j.prims[m], j.bounds[m], [&](const GridStep<kK>& s) {
      hit = hit | s.active;
      if constexpr (Q == Query::kClosest) {
        // The first cell of each grid has that grid's smallest t. When its piece is a single
        // point the next cell starts at the same t, and the tie goes to the smaller cell index
        // (hit.h): the walk goes on while a lane's piece has zero length.
        const B upd = s.active & ((s.t_enter < best_t) | ((s.t_enter == best_t) & (id == best_id) & (s.cell < best_cell)));
        best_t = select(upd, s.t_enter, best_t);
        best_exit = select(upd, s.t_exit, best_exit);
        best_id = select(upd, id, best_id);
        best_cell = select(upd, s.cell, best_cell);
        if constexpr (kWantFields)
          for (int a = 0; a < 3; ++a) ng[a] = select(upd, s.ng[a], ng[a]);
        return any(s.active & (s.t_exit == s.t_enter));
      } else if constexpr (Q == Query::kCount) {
        count = select(s.active, count + I(1), count);
        return true;
      } else {
        std::uint32_t bits = movemask(s.active);
        while (bits) {
          const int lane = __builtin_ctz(bits);
          bits &= bits - 1;
          HitRecord rec;
          rec.ray = static_cast<std::uint32_t>(i + lane);
          rec.id = j.ids[m];
          rec.sub = extract(s.cell, lane);
          rec.t = extract(s.t_enter, lane);
          rec.t_exit = extract(s.t_exit, lane);
          if (f & kFieldNormal) rec.ng = glm::vec3(extract(s.ng[0], lane), extract(s.ng[1], lane), extract(s.ng[2], lane));
          records->push(rec);
        }
        return true;
      }
    });
  }
  st.put(out.status, i, select(r.valid, select(hit, I(kHit), I(kMiss)), I(kInvalid)));
  if constexpr (Q == Query::kClosest) {
    st.put(out.t, i, select(hit, best_t, zero));
    st.put(out.t_exit, i, select(hit, best_exit, zero));
    st.put(out.id, i, best_id);
    st.put(out.sub, i, best_cell);
    if constexpr (kWantFields) {
      for (int a = 0; a < 3; ++a) st.put(out.ng[a], i, ng[a]);
      st.put(out.u, i, zero);  // (u, v) of grid cells are placed after the walk (dispatch.cpp)
      st.put(out.v, i, zero);
    }
  }
  if constexpr (Q == Query::kCount) st.put(out.count, i, count);
}

/// Many rays × grids for one query mode: the DDA walk, every cell reported as a hit of its grid
/// (sub = cell). kWantFields: the closest query also writes the normal and (u, v).
template <Query Q, bool kWantFields, class S>
void trace_grids_mode(const Job<Grid>& j, S st) {
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  [[maybe_unused]] RecordBuffer* records = nullptr;
  [[maybe_unused]] alignas(64) unsigned char record_space[sizeof(RecordBuffer)];
  if constexpr (Q == Query::kAll) records = new (record_space) RecordBuffer(j.sink);
  RayArrays arrays = ray_arrays(rays);
  for (std::size_t i = 0; i < n; i += kK) {
    RayK<kK> r = load_rays<kK>(arrays, i);
    trace_grids_packet<Q, kWantFields>(j, r, i, st, records);
  }
  if constexpr (Q == Query::kAll) records->~RecordBuffer();
}

/// Many rays × one grid, closest query without normal or uv, K > 1: the results of
/// trace_grids_mode from the walk's set-up alone. The first cell is the answer unless its piece is
/// a single point (the walk then goes on to the next cell at the same t, hit.h's tie rule): a
/// packet with such a lane takes trace_grids_mode's walk instead. (At K = 1 this loop measured
/// 10% slower than the walk on 16M rays, so the scalar width keeps the walk.)
template <class S>
void trace_one_grid_closest(const Job<Grid>& j, S st) {
  const RayBatch& rays = *j.rays;
  const std::size_t n = rays.padded_size();
  const detail::HitOut out = j.out;
  // Copies: the output stores may alias the job's arrays, and the loop would reread them after each.
  const Grid g = j.prims[0];
  const GridBoundaries gb = j.bounds[0];
  const I id(j.ids[0]);
  const F zero(0.0f);
  RayArrays arrays = ray_arrays(rays);
  // The first piece's exit, and whether a lane's first piece is a single point.
  const auto first_exit = [&](const GridStart<kK>& w, B& single) ISECT_INLINE_LAMBDA {
    const F t_exit = grid_piece_exit<kK>(w.t_next, w.clip.t_exit, w.clip.t);
    single = w.clip.hit & (t_exit == w.clip.t);
    return t_exit;
  };
  const auto put = [&](std::size_t i, const RayK<kK>& r, const GridStart<kK>& w, F t_exit) ISECT_INLINE_LAMBDA {
    const B hit = w.clip.hit;
    st.put(out.status, i, select(r.valid, select(hit, I(kHit), I(kMiss)), I(kInvalid)));
    st.put(out.t, i, select(hit, w.clip.t, zero));
    st.put(out.t_exit, i, select(hit, t_exit, zero));
    st.put(out.id, i, select(hit, id, I(-1)));
    st.put(out.sub, i, select(hit, grid_cell_number<kK>(gb, w.c), I(-1)));
  };
  std::size_t first = 0;
  // Two packets at a time, stage by stage (as the one-sphere loop in quadric_isa.cpp): the
  // set-up is one long dependency chain per packet (the clip's division, the entry point, the
  // cell guess's division, the crossings), which the other packet's stages run beside.
  for (; first + 2 * kK <= n; first += 2 * kK) {
    RayK<kK> r0 = load_rays<kK>(arrays, first);
    RayK<kK> r1 = load_rays<kK>(arrays, first + kK);
    GridStart<kK> w0, w1;
    grid_clip<kK>(r0, g, w0);
    grid_clip<kK>(r1, g, w1);
    grid_enter<kK>(r0, g, gb, w0);
    grid_enter<kK>(r1, g, gb, w1);
    B single0, single1;
    const F e0 = first_exit(w0, single0);
    const F e1 = first_exit(w1, single1);
    if (any(single0 | single1)) [[unlikely]] {
      if (any(single0)) trace_grids_packet<Query::kClosest, false>(j, r0, first, st, nullptr);
      else put(first, r0, w0, e0);
      if (any(single1)) trace_grids_packet<Query::kClosest, false>(j, r1, first + kK, st, nullptr);
      else put(first + kK, r1, w1, e1);
      continue;
    }
    put(first, r0, w0, e0);
    put(first + kK, r1, w1, e1);
  }
  for (std::size_t i = first; i < n; i += kK) {
    RayK<kK> r = load_rays<kK>(arrays, i);
    GridStart<kK> w;
    grid_clip<kK>(r, g, w);
    grid_enter<kK>(r, g, gb, w);
    B single;
    const F e = first_exit(w, single);
    if (any(single)) [[unlikely]] trace_grids_packet<Query::kClosest, false>(j, r, i, st, nullptr);
    else put(i, r, w, e);
  }
}

/// Many rays × grids, in every query mode. One grid takes the fixed stores of run_one_prim.
void trace_grids(const Job<Grid>& j) {
  const HitOut& o = j.out;
  if (run_one_prim<kK, true>(j.count, j.query, j.fields, o.stream, o.t && o.t_exit && o.id && o.sub,
                             [&]<Query Q, bool kWantFields>(auto st) {
                               if constexpr (Q == Query::kClosest && !kWantFields && kK > 1) trace_one_grid_closest(j, st);
                               else trace_grids_mode<Q, kWantFields>(j, st);
                             }))
    return;
  const DynamicStores<kK> st{o.stream};
  const bool fields = (j.fields & (kFieldNormal | kFieldUV)) != 0;
  switch (j.query) {
    case Query::kClosest:
      return fields ? trace_grids_mode<Query::kClosest, true>(j, st) : trace_grids_mode<Query::kClosest, false>(j, st);
    case Query::kAny: return trace_grids_mode<Query::kAny, false>(j, st);
    case Query::kCount: return trace_grids_mode<Query::kCount, false>(j, st);
    case Query::kAll: return trace_grids_mode<Query::kAll, false>(j, st);
  }
}

void box_fast(const Job<Box>& j) { trace_prims<BoxAdapter<BoxFast>>(j); }
void box_robust(const Job<Box>& j) { trace_prims<BoxAdapter<BoxRobust>>(j); }
void obb_fast(const Job<Obb>& j) { trace_prims<ObbAdapter<BoxFast>>(j); }
void obb_robust(const Job<Obb>& j) { trace_prims<ObbAdapter<BoxRobust>>(j); }

void block_fast(const Ray& r, const BoxBlockView& b, float* t, std::uint32_t* w) { intersect_block<BoxFast, kK>(r, b, t, w); }
void block_robust(const Ray& r, const BoxBlockView& b, float* t, std::uint32_t* w) {
  intersect_block<BoxRobust, kK>(r, b, t, w);
}

constexpr KernelTable kTable{box_fast, box_robust, obb_fast, obb_robust, trace_grids, block_fast, block_robust};

}  // namespace

template <>
const KernelTable& kernel_table<ISECT_TARGET_ISA>() {
  return kTable;
}

}  // namespace isect::detail
