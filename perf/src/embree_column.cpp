// EmbreeColumn (see embree_column.h).
#include "isect/perf/embree_column.h"

#include <stdexcept>

namespace isect::perf {

struct EmbreeColumn::Impl {};

EmbreeColumn EmbreeColumn::create() {
  return disabled("not measured: the embree_ref one-box scene is not in this build yet");
}

EmbreeColumn EmbreeColumn::disabled(std::string why) {
  EmbreeColumn c;
  c.status_ = std::move(why);
  return c;
}

void EmbreeColumn::trace(const RayBatch&, float*, std::int32_t*) const {
  throw std::logic_error("EmbreeColumn::trace: column unavailable (" + status_ + ")");
}

Measurement EmbreeColumn::measure(const RayBatch&, double, int) const {
  throw std::logic_error("EmbreeColumn::measure: column unavailable (" + status_ + ")");
}

}  // namespace isect::perf
