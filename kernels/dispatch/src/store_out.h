// Output stores of the per-ISA trace loops (box_isa.cpp, triangle_isa.cpp, quadric_isa.cpp).
// Included by each ISA unit after it has defined its width: internal linkage, so every unit keeps
// its own copy, compiled with its own flags (jobs.h).
//
// A loop writes through a store policy `st` (st.put(array, i, packet)), chosen once per trace:
//   DynamicStores  tests each array for null (not asked for) and the streaming flag at every store.
//                  Loops over many primitives use it: their per-packet work hides the tests.
//   FixedStores    the streaming choice and whether arrays may be absent are template parameters.
//                  Loops over one primitive use it (with_one_prim_stores): their whole packet is a
//                  few dozen operations, and the per-store tests cost about a tenth of it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "isect/hit.h"
#include "isect/simd/simd.h"

namespace isect::detail {
namespace {

/// One packet of K results at index i of an output array, skipped when the array was not asked
/// for (null); `nt`: with non-temporal stores (HitOut::stream; the same for every packet of a
/// trace, so the branch is predicted).
/// K = 1 has no streaming store (simd.h), so it does not test `nt`.
template <int K>
ISECT_INLINE void store_out(float* p, std::size_t i, vfloat<K> v, bool nt) {
  if (!p) return;
  if (K > 1 && nt) stream<K>(p + i, v);
  else store<K>(p + i, v);
}
template <int K>
ISECT_INLINE void store_out(std::int32_t* p, std::size_t i, vint<K> v, bool nt) {
  if (!p) return;
  if (K > 1 && nt) stream<K>(p + i, v);
  else store<K>(p + i, v);
}

/// Stores decided at every packet: store_out with the trace's streaming flag.
template <int K>
struct DynamicStores {
  bool nt = false;
  ISECT_INLINE void put(float* p, std::size_t i, vfloat<K> v) const { store_out<K>(p, i, v, nt); }
  ISECT_INLINE void put(std::int32_t* p, std::size_t i, vint<K> v) const { store_out<K>(p, i, v, nt); }
};

/// Stores fixed for a whole trace: kStream, non-temporal (K > 1 only); kChecked, an array may be
/// null and is tested first. Unchecked, every array the loop writes must be present.
template <int K, bool kStream, bool kChecked>
struct FixedStores {
  static_assert(K > 1 || !kStream, "K = 1 has no streaming store");
  template <class T, class V>
  static ISECT_INLINE void put(T* p, std::size_t i, V v) {
    if constexpr (kChecked)
      if (!p) return;
    if constexpr (kStream) stream<K>(p + i, v);
    else store<K>(p + i, v);
  }
};

/// Calls body(st) with the FixedStores of a loop over one primitive: streaming when `stream`
/// (K > 1), unchecked when `complete` (every array the loop writes is present) and kMayUncheck.
/// Loops that write the optional fields (normal, uv) pass kMayUncheck = false and keep the tests:
/// one copy fewer of their larger bodies, whose work hides the tests anyway.
template <int K, bool kMayUncheck, class Body>
ISECT_INLINE void with_one_prim_stores(bool stream, bool complete, Body&& body) {
  if constexpr (K > 1) {
    if (stream) {
      if constexpr (kMayUncheck)
        if (complete) return body(FixedStores<K, true, false>{});
      return body(FixedStores<K, true, true>{});
    }
  }
  if constexpr (kMayUncheck)
    if (complete) return body(FixedStores<K, false, false>{});
  return body(FixedStores<K, false, true>{});
}

/// Runs a job over one primitive in the family's one-primitive loop, called as
/// loop.template operator()<Q, kWantFields>(st) with the FixedStores of the trace, and returns
/// true; returns false, running nothing, for the jobs left to the general loops: several
/// primitives, all-hits queries, and closest queries with normal or uv unless kFieldsLoop (the
/// family has a one-primitive loop that writes them). `complete`: every array that a closest query
/// without normal and uv writes is present (status and count always are).
template <int K, bool kFieldsLoop, class Loop>
ISECT_INLINE bool run_one_prim(std::size_t count, Query query, Fields fields, bool stream, bool complete, Loop&& loop) {
  if (count != 1) return false;
  switch (query) {
    case Query::kClosest:
      if (fields & (kFieldNormal | kFieldUV)) {
        if constexpr (kFieldsLoop) {
          with_one_prim_stores<K, false>(stream, false,
                                         [&](auto st) { loop.template operator()<Query::kClosest, true>(st); });
          return true;
        }
        return false;
      }
      with_one_prim_stores<K, true>(stream, complete,
                                    [&](auto st) { loop.template operator()<Query::kClosest, false>(st); });
      return true;
    case Query::kAny:
      with_one_prim_stores<K, true>(stream, true, [&](auto st) { loop.template operator()<Query::kAny, false>(st); });
      return true;
    case Query::kCount:
      with_one_prim_stores<K, true>(stream, true, [&](auto st) { loop.template operator()<Query::kCount, false>(st); });
      return true;
    case Query::kAll: return false;
  }
  return false;
}

}  // namespace
}  // namespace isect::detail
