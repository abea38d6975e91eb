// EmbreeColumn (see embree_column.h): the embree_ref oracle's one-box user-geometry scene.
//
// Timing set-up, chosen to give Embree its best case rather than the oracle's strictest one:
// a single-threaded device ("threads=1", like our kernels), RTC_SCENE_FLAG_NONE (Embree's own
// default traversal, not the oracle's robust flag), the scalar box.slab test as the user-geometry
// callback, closest hit with t only, and FTZ/DAZ on during the trace as Embree's manual recommends.
#include "isect/perf/embree_column.h"

#include <exception>
#include <limits>
#include <stdexcept>

#include "isect/embree/ftz.h"
#include "isect/embree/oracle.h"
#include "isect/perf/workload.h"

namespace isect::perf {

struct EmbreeColumn::Impl {
  embree::Device device{"threads=1"};
  embree::EmbreeScene scene;
  mutable TraceResult out;

  Impl() : scene(device, unit_scene(PrimitiveType::kBox), embree::kernel_callbacks(), options()) {}
  static embree::BuildOptions options() {
    embree::BuildOptions o;
    o.robust = false;
    return o;
  }
  void run(const RayBatch& rays) const {
    const embree::ScopedFtzDaz ftz;
    embree::trace(scene, rays, TraceRequest{Query::kClosest, kFieldT}, embree::EntryPoint::k16, out);
  }
};

EmbreeColumn EmbreeColumn::create() {
  EmbreeColumn c;
  try {
    c.impl_ = std::make_shared<Impl>();
    c.status_ = "measured";
  } catch (const std::exception& e) {
    c.impl_.reset();
    c.status_ = std::string("not measured: Embree scene failed: ") + e.what();
  }
  return c;
}

EmbreeColumn EmbreeColumn::disabled(std::string why) {
  EmbreeColumn c;
  c.status_ = std::move(why);
  return c;
}

void EmbreeColumn::trace(const RayBatch& rays, float* t, std::int32_t* status) const {
  if (!impl_) throw std::logic_error("EmbreeColumn::trace: column unavailable (" + status_ + ")");
  impl_->run(rays);
  const HitBuffer& h = impl_->out.hits;
  for (std::size_t i = 0; i < rays.padded_size(); ++i) {
    const bool hit = i < h.status.size() && h.status[i] == kHit;
    status[i] = hit ? 1 : 0;
    t[i] = hit ? h.t[i] : std::numeric_limits<float>::infinity();
  }
}

Measurement EmbreeColumn::measure(const RayBatch& rays, double min_time, int repetitions) const {
  if (!impl_) throw std::logic_error("EmbreeColumn::measure: column unavailable (" + status_ + ")");
  return perf::measure([&] { impl_->run(rays); }, min_time, repetitions);
}

}  // namespace isect::perf
