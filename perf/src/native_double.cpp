// plain_moller_double_obliged_rays (baseline.h): the textbook Möller–Trumbore loop of native.cpp
// computed in double from the float inputs, with triangle.moller's promises added one at a time.
//
// Its own unit because it needs one flag more than native.cpp: -fno-trapping-math. Without it GCC 12
// does not if-convert the double division of this loop and leaves it scalar (about a fifth of the
// vectorized rate); the float loops vectorize without it, and native.cpp keeps their flags as they
// are so that the bars of `isect bench` do not move. The flag tells the compiler that no
// floating-point trap is enabled (none is): every result is the same IEEE arithmetic either way.
#include <cstdint>

#include "isect/perf/baseline.h"
#include "native_common.h"

namespace isect::perf {

namespace {

struct MollerTriD {
  double v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z;
};

// Differences of floats are exact in double, so the edges are the exact ones.
MollerTriD moller_tri_double(const Triangle& tri) {
  MollerTriD c;
  c.v0x = tri.v0.x, c.v0y = tri.v0.y, c.v0z = tri.v0.z;
  c.e1x = double(tri.v1.x) - c.v0x, c.e1y = double(tri.v1.y) - c.v0y, c.e1z = double(tri.v1.z) - c.v0z;
  c.e2x = double(tri.v2.x) - c.v0x, c.e2y = double(tri.v2.y) - c.v0y, c.e2z = double(tri.v2.z) - c.v0z;
  return c;
}

// The textbook test of native.cpp (one division, u, v, t scaled by 1/det) in double; t is rounded
// to float once, at the end.
template <int L>
[[gnu::noinline]] void moller_double_loop(std::size_t n, const float* __restrict ox, const float* __restrict oy,
                                          const float* __restrict oz, const float* __restrict dx,
                                          const float* __restrict dy, const float* __restrict dz,
                                          const float* __restrict tn, const float* __restrict tf, const MollerTriD c,
                                          float* __restrict t, std::int32_t* __restrict id,
                                          std::int32_t* __restrict sub, std::int32_t* __restrict status) {
  for (std::size_t i = 0; i < n; ++i) {
    const double x = native::read_dir<L >= 4>(dx[i]), y = native::read_dir<L >= 4>(dy[i]),
                 z = native::read_dir<L >= 4>(dz[i]);
    const double px = y * c.e2z - z * c.e2y, py = z * c.e2x - x * c.e2z, pz = x * c.e2y - y * c.e2x;
    const double det = c.e1x * px + c.e1y * py + c.e1z * pz;
    const double inv = 1.0 / det;
    const double sx = double(ox[i]) - c.v0x, sy = double(oy[i]) - c.v0y, sz = double(oz[i]) - c.v0z;
    const double u = (sx * px + sy * py + sz * pz) * inv;
    const double qx = sy * c.e1z - sz * c.e1y, qy = sz * c.e1x - sx * c.e1z, qz = sx * c.e1y - sy * c.e1x;
    const double v = (x * qx + y * qy + z * qz) * inv;
    const double td = (c.e2x * qx + c.e2y * qy + c.e2z * qz) * inv;
    const bool inside = (det != 0.0) & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (td >= double(tn[i])) &
                        (td <= double(tf[i]));
    bool valid = true;
    if constexpr (L >= 1) valid = native::finite_ray(ox[i], oy[i], oz[i], dx[i], dy[i], dz[i], tn[i], tf[i]);
    native::put_moller_level<L>(i, valid, valid & inside, static_cast<float>(td), t, id, sub, status);
  }
}

}  // namespace

void plain_moller_double_obliged_rays(const RayBatch& rays, const Triangle& tri, MollerObligation upto, float* t,
                                      std::int32_t* id, std::int32_t* sub, std::int32_t* status) {
  const MollerTriD c = moller_tri_double(tri);
  native::with_moller_level(upto, [&]<int L>() {
    moller_double_loop<L>(rays.padded_size(), rays.org(0), rays.org(1), rays.org(2), rays.dir(0), rays.dir(1),
                          rays.dir(2), rays.tnear(), rays.tfar(), c, t, id, sub, status);
  });
}

}  // namespace isect::perf
