// isect/perf/embree_column.h — Embree on the same rays, 16 rays at a time with rtcIntersect16 /
// rtcOccluded16.
//
// Two ways of calling Embree (EmbreePath):
//   * kOracle: the embree_ref oracle (isect/embree/oracle.h) with RTC_SCENE_FLAG_NONE. The box
//     family's one-box scene is user geometry with the scalar box.slab test as callback; triangles
//     and quads are Embree's native geometry behind the oracle's filter functions. The timing
//     includes the oracle's own work per call (per-ray job tables, the filters, a TraceResult).
//   * kDirect: perf's own lean integration for native triangles, quads, spheres
//     (RTC_GEOMETRY_TYPE_SPHERE_POINT) and disks (RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT): one
//     geometry, no filter,
//     RTC_SCENE_FLAG_NONE, build quality medium; each packet of 16 SoA rays is copied into an
//     RTCRayHit16 and the hits are copied out (t, primID, and u, v, Ng when asked). This is what a
//     renderer calling Embree directly pays, and the column the triangle family is compared with.
// Both: a single-threaded device ("threads=1", like our kernels) and FTZ/DAZ on during the trace,
// as Embree's manual recommends.
//
// When the build has no usable Embree the column is *unavailable* and says why; callers leave the
// Embree figures empty (null in JSON) rather than inventing them.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "isect/dispatch.h"
#include "isect/hit.h"
#include "isect/perf/timer.h"
#include "isect/primitives.h"
#include "isect/ray.h"

namespace isect::perf {

enum class EmbreePath { kOracle, kDirect };
/// "oracle", "direct".
std::string_view embree_path_name(EmbreePath p);

/// Closest-hit output of a column (padded_size() entries each): status 1/0, t (+inf on a miss),
/// id = primitive index (−1 on a miss).
struct EmbreeHits {
  std::vector<std::int32_t> status;
  std::vector<float> t;
  std::vector<std::int32_t> id;
};

class EmbreeColumn {
 public:
  /// The box family's column: the oracle's one-box scene (the unit box of perf/workload.h).
  static EmbreeColumn create();
  /// The one-primitive scene unit_scene(type) (kTriangle, kQuad, kSphere, kDisk: native geometry;
  /// kBox, kObb, kGrid: the one-box column; every other type: the oracle's user geometry with the
  /// library's scalar kernel as callback, whatever `path` says, since Embree has no such geometry
  /// and only the oracle has user geometry).
  static EmbreeColumn create(PrimitiveType type, EmbreePath path = EmbreePath::kDirect);
  /// A BVH over the given triangles (native triangle geometry; primitive index = position).
  static EmbreeColumn create(const std::vector<Triangle>& triangles, EmbreePath path = EmbreePath::kDirect);
  /// An unavailable column with the given reason.
  static EmbreeColumn disabled(std::string why);

  bool available() const { return impl_ != nullptr; }
  /// "measured" when available, else the reason it is not.
  const std::string& status() const { return status_; }
  /// Which integration this column times.
  EmbreePath path() const { return path_; }

  /// Closest hits of every padded lane of the batch. Precondition: available().
  void trace(const RayBatch& rays, EmbreeHits& out) const;
  /// Closest hits: t = hit distance (+inf on a miss), status 1/0. Precondition: available().
  void trace(const RayBatch& rays, float* t, std::int32_t* status) const;
  /// perf::measure of one query on this batch into buffers owned by the column: kClosest (with the
  /// fields given: t and id always; normal and uv copied out when asked), kAny (rtcOccluded16),
  /// kCount (timed as closest: one primitive is hit at most once). The box column always runs the
  /// closest query with t only, as before. Precondition: available().
  Measurement measure(const RayBatch& rays, double min_time, int repetitions, Query query = Query::kClosest,
                      Fields fields = kFieldT) const;
  /// One call of the query measure() times.
  void run(const RayBatch& rays, Query query = Query::kClosest, Fields fields = kFieldT) const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
  std::string status_;
  EmbreePath path_ = EmbreePath::kOracle;
};

}  // namespace isect::perf
