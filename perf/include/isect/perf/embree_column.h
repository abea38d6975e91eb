// isect/perf/embree_column.h — Embree on the same rays, 16 rays at a time with rtcIntersect16 /
// rtcOccluded16.
//
// Two ways of calling Embree (EmbreePath):
//   * kOracle: the embree_ref oracle (isect/embree/oracle.h) with RTC_SCENE_FLAG_NONE. User
//     geometry (the box family's one-box scene and every shape Embree has no geometry for) runs
//     the library's scalar kernel as callback; triangles, quads, spheres and discs are Embree's
//     native geometry behind the oracle's filter functions. The timing includes the oracle's own
//     work per call (per-ray job tables, the filters, a TraceResult).
//   * kDirect (the default): perf's own lean integration, one geometry, no filter,
//     RTC_SCENE_FLAG_NONE, build quality medium. Native geometry for triangles, quads, spheres
//     (RTC_GEOMETRY_TYPE_SPHERE_POINT) and disks (RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT); for the
//     box family (the unit box), planes, cylinders, ellipsoids, cones and general quadrics one
//     RTC_GEOMETRY_TYPE_USER primitive with the oracle's bounds (embree::user_bounds) whose
//     callbacks run the same scalar kernel as the oracle's (embree::kernel_callbacks()) lane by
//     lane, for packets of any width. Each packet of 16 SoA rays is copied into an RTCRayHit16 and
//     the hits are copied out (t, primID, and u, v, Ng when asked). This is what a renderer calling
//     Embree directly pays.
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
  /// The one-primitive scene unit_scene(type) through `path` (kTriangle, kQuad, kSphere, kDisk:
  /// native geometry; kBox, kObb, kGrid: the one unit box; every other type: user geometry with
  /// the library's scalar kernel as callback, since Embree has no such geometry).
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
  /// Occlusion (rtcOccluded16) of every padded lane: status 1 when the segment hits. Precondition:
  /// available().
  void occluded(const RayBatch& rays, std::vector<std::int32_t>& status) const;
  /// perf::measure of one query on this batch into buffers owned by the column: kClosest (with the
  /// fields given: t and id always; normal and uv copied out when asked), kAny (rtcOccluded16),
  /// kCount (timed as closest: one primitive is hit at most once). The oracle's box column always
  /// runs the closest query with t only. Precondition: available().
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
