// Deterministic workloads (see workload.h): a splitmix64-style hash of (seed, index, stream).
#include "isect/perf/workload.h"

#include <cmath>

namespace isect::perf {

namespace {

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Uniform double in [0, 1) from draw number k of ray i.
double uniform(std::uint64_t seed, std::size_t i, unsigned k) {
  const std::uint64_t h = mix(mix(seed ^ mix(static_cast<std::uint64_t>(i))) + k);
  return static_cast<double>(h >> 11) * 0x1p-53;
}

struct V3 {
  double x, y, z;
};

V3 unit_vector(double u, double v) {
  const double z = 2.0 * u - 1.0;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = 2.0 * 3.14159265358979323846 * v;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

bool workload_ray_hits(std::uint64_t seed, std::size_t i) { return uniform(seed, i, 0) < 0.5; }

Ray workload_ray(std::uint64_t seed, std::size_t i) {
  const V3 c{0.5, 0.5, 0.5};
  const V3 s = unit_vector(uniform(seed, i, 1), uniform(seed, i, 2));
  const V3 o{c.x + 2.0 * s.x, c.y + 2.0 * s.y, c.z + 2.0 * s.z};
  V3 d;
  if (workload_ray_hits(seed, i)) {
    const V3 p{0.1 + 0.8 * uniform(seed, i, 3), 0.1 + 0.8 * uniform(seed, i, 4), 0.1 + 0.8 * uniform(seed, i, 5)};
    d = {p.x - o.x, p.y - o.y, p.z - o.z};
  } else {
    d = unit_vector(uniform(seed, i, 3), uniform(seed, i, 4));
    // Into the half-space facing away from the centre, i.e. along +s.
    if (d.x * s.x + d.y * s.y + d.z * s.z < 0.0) d = {-d.x, -d.y, -d.z};
  }
  const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  Ray r;
  r.org = {static_cast<float>(o.x), static_cast<float>(o.y), static_cast<float>(o.z)};
  r.dir = {static_cast<float>(d.x / len), static_cast<float>(d.y / len), static_cast<float>(d.z / len)};
  r.tnear = 0.0f;
  r.tfar = 16.0f;
  return r;
}

RayBatch make_rays(std::size_t n, std::uint64_t seed) {
  RayBatch b(n);
  for (std::size_t i = 0; i < n; ++i) b.set(i, workload_ray(seed, i));
  return b;
}

Scene unit_scene(PrimitiveType type) {
  Scene s;
  switch (type) {
    case PrimitiveType::kBox: s.add(kUnitBox); break;
    case PrimitiveType::kObb: s.add(Obb{{0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, glm::mat3(1.0f)}); break;
    case PrimitiveType::kGrid:
      s.add(Grid{kUnitBox.lo, kUnitBox.hi, glm::ivec3(kGridCells)});
      break;
  }
  return s;
}

BoxArray box_row(std::size_t m) {
  BoxArray a(m);
  for (std::size_t j = 0; j < m; ++j) {
    const float dx = 2.0f * static_cast<float>(j);
    const float dy = j % 2 == 1 ? 2.0f : 0.0f;
    a.set(j, Box{{kUnitBox.lo.x + dx, kUnitBox.lo.y + dy, kUnitBox.lo.z},
                 {kUnitBox.hi.x + dx, kUnitBox.hi.y + dy, kUnitBox.hi.z}});
  }
  return a;
}

Ray box_row_ray() {
  Ray r;
  r.org = {-1.0f, 0.5f, 0.5f};
  r.dir = {1.0f, 0x1p-10f, -0x1p-11f};
  r.tnear = 0.0f;
  r.tfar = kMaxFloat;
  return r;
}

}  // namespace isect::perf
