// isect/hit.h — what a query asks for and where kernels put the answer.
//
// A query names a mode (closest, any, all, count) and the hit fields it needs. Kernels compute and
// store only the fields asked for; a buffer holds arrays only for those fields.
#pragma once

#include <glm/vec3.hpp>

#include <algorithm>
#include <cstdint>
#include <string_view>
#include <vector>

#include "isect/aligned.h"

namespace isect {

enum class Query : std::uint8_t {
  kClosest,  ///< the hit with the smallest t (ties: smallest primitive id, then smallest sub-index)
  kAny,      ///< hit or not (occlusion); no other field
  kAll,      ///< every hit in [tnear, tfar], sorted by t, then primitive id, then sub-index
  kCount,    ///< the number of hits in [tnear, tfar]
};

/// Hit fields as a bit set. The hit status is always written.
enum Field : unsigned {
  kFieldT = 1u << 0,       ///< t of the hit (and t_exit for boxes, OBBs and grid cells)
  kFieldId = 1u << 1,      ///< primitive id (index in the scene) and sub-index (grid cell, …)
  kFieldNormal = 1u << 2,  ///< geometric normal (unit for boxes; family docs say which)
  kFieldUV = 1u << 3,      ///< parametric coordinates (family docs say which)
};
using Fields = unsigned;
inline constexpr Fields kAllFields = kFieldT | kFieldId | kFieldNormal | kFieldUV;

enum HitStatus : std::int32_t { kMiss = 0, kHit = 1, kInvalid = -1 };

/// Per-ray results of a closest, any or count query, structure of arrays, padded like RayBatch.
/// Arrays of fields not requested stay empty. On a miss, fields hold t = 0, id = sub = −1, normal
/// and (u, v) = 0.
///
/// t_exit is the far end of a hit that is an interval: a box, an OBB or a grid cell. Scenes
/// without those primitives hit only points (triangles, quads, quadric surfaces), where the exit
/// would equal t, and leave t_exit empty, so that no array is written that repeats another; exit(i)
/// reads it either way.
struct HitBuffer {
  Fields fields = 0;
  AlignedVector<std::int32_t> status;  ///< HitStatus
  AlignedVector<float> t;              ///< kFieldT
  AlignedVector<float> t_exit;         ///< kFieldT, scenes with boxes, OBBs or grids (else empty)
  AlignedVector<std::int32_t> id, sub; ///< kFieldId (−1 on a miss)
  AlignedVector<float> ng[3];          ///< kFieldNormal
  AlignedVector<float> u, v;           ///< kFieldUV
  AlignedVector<std::int32_t> count;   ///< Query::kCount

  /// Sizes the arrays for a query and fills them with the miss values. Field arrays exist for
  /// closest queries only (all-hits records carry their own fields); the count array for count
  /// queries.
  void reset(std::size_t padded, Fields f, Query q, bool intervals = true) {
    shape(padded, f, q, intervals);
    std::fill(status.begin(), status.end(), kMiss);
    for (auto* a : {&t, &t_exit, &ng[0], &ng[1], &ng[2], &u, &v}) std::fill(a->begin(), a->end(), 0.0f);
    for (auto* a : {&id, &sub}) std::fill(a->begin(), a->end(), -1);
    std::fill(count.begin(), count.end(), 0);
  }
  /// Sizes the arrays like reset() without writing them: for writers that set every entry.
  void shape(std::size_t padded, Fields f, Query q, bool intervals = true) {
    fields = f;
    status.resize(padded);
    const bool closest = q == Query::kClosest;
    auto sized = [&](auto& a, bool want) {
      if (want) a.resize(padded);
      else a.clear();
    };
    sized(t, closest && (f & kFieldT));
    sized(t_exit, closest && (f & kFieldT) && intervals);
    sized(id, closest && (f & kFieldId));
    sized(sub, closest && (f & kFieldId));
    for (auto& n : ng) sized(n, closest && (f & kFieldNormal));
    sized(u, closest && (f & kFieldUV));
    sized(v, closest && (f & kFieldUV));
    sized(count, q == Query::kCount);
  }
  /// The exit of ray i's hit: t_exit[i], or t[i] when the scene's hits are points (t_exit empty).
  float exit(std::size_t i) const { return t_exit.empty() ? t[i] : t_exit[i]; }
};

/// One hit of an all-hits query.
struct HitRecord {
  std::uint32_t ray = 0;
  std::int32_t id = -1;
  std::int32_t sub = -1;  ///< grid cell (linear x + nx·(y + ny·z)), mesh face, sphere root (0 entering, 1 exiting), else −1
  float t = 0.0f, t_exit = 0.0f;
  glm::vec3 ng{0.0f};
  float u = 0.0f, v = 0.0f;
};

inline std::string_view query_name(Query q) {
  switch (q) {
    case Query::kClosest: return "closest";
    case Query::kAny: return "any";
    case Query::kAll: return "all";
    case Query::kCount: return "count";
  }
  return "?";
}

}  // namespace isect
