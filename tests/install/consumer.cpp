#include <isect/box.h>
#include <isect/dispatch.h>

#include <cstdio>

int main() {
  const isect::SingleHit h = isect::intersect_single<isect::BoxRobust>(
      isect::Ray{{-5, 0, 0}, {1, 0, 0}}, isect::Box{{-1, -1, -1}, {1, 1, 1}});
  isect::Scene s;
  s.add(isect::Box{{-1, -1, -1}, {1, 1, 1}});
  isect::RayBatch rays(1);
  rays.set(0, isect::Ray{{-5, 0, 0}, {1, 0, 0}});
  isect::TraceResult out;
  const isect::Variant* v[] = {isect::find_variant("box.slab")};
  isect::trace_scene(s, rays, {isect::Query::kClosest, isect::kFieldT}, isect::best_isa(), v, out);
  std::printf("%g %g\n", h.t, out.hits.t[0]);
  return h.hit && h.t == 4.0f && out.hits.t[0] == 4.0f ? 0 : 1;
}
