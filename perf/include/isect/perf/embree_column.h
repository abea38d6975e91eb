// isect/perf/embree_column.h — Embree on the same rays: the one-box user-geometry scene of
// embree_ref/ traced 16 rays at a time with rtcIntersect16.
//
// When the build has no usable Embree oracle the column is *unavailable* and says why; callers
// leave the Embree figures empty (null in JSON) rather than inventing them.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "isect/perf/timer.h"
#include "isect/ray.h"

namespace isect::perf {

class EmbreeColumn {
 public:
  /// The Embree one-box scene (the unit box of perf/workload.h), or an unavailable column.
  static EmbreeColumn create();
  /// An unavailable column with the given reason.
  static EmbreeColumn disabled(std::string why);

  bool available() const { return impl_ != nullptr; }
  /// "measured" when available, else the reason it is not.
  const std::string& status() const { return status_; }
  /// Traces every padded lane of the batch; t = hit distance (+inf on a miss), status 1/0.
  /// Precondition: available().
  void trace(const RayBatch& rays, float* t, std::int32_t* status) const;
  /// perf::measure of trace() on this batch into scratch buffers owned by the column.
  Measurement measure(const RayBatch& rays, double min_time, int repetitions) const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
  std::string status_;
};

}  // namespace isect::perf
