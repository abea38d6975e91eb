// Plain compiler-vectorized baselines and the streaming-bandwidth probe (see baseline.h).
//
// This TU alone is compiled with -O3 -march=native (and the global -ffp-contract=off); its plain
// loops hold no intrinsics on purpose, since they are the "what the compiler gives for free" bar.
// The __restrict qualifiers are what lets the auto-vectorizer ignore aliasing between the arrays.
// The bandwidth probe is the exception: it is the roof, written with the stores that reach it.
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "isect/perf/baseline.h"
#include "native_common.h"

namespace isect::perf {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();

template <bool WithT>
void slab_rays_loop(std::size_t n, const float* __restrict ox, const float* __restrict oy,
                    const float* __restrict oz, const float* __restrict dx, const float* __restrict dy,
                    const float* __restrict dz, const float* __restrict tn, const float* __restrict tf,
                    const Box box, float* __restrict t, std::int32_t* __restrict status) {
  const float lx = box.lo.x, ly = box.lo.y, lz = box.lo.z;
  const float hx = box.hi.x, hy = box.hi.y, hz = box.hi.z;
  for (std::size_t i = 0; i < n; ++i) {
    const float ix = 1.0f / dx[i], iy = 1.0f / dy[i], iz = 1.0f / dz[i];
    const float ax = (lx - ox[i]) * ix, bx = (hx - ox[i]) * ix;
    const float ay = (ly - oy[i]) * iy, by = (hy - oy[i]) * iy;
    const float az = (lz - oz[i]) * iz, bz = (hz - oz[i]) * iz;
    const float t0 = std::max(std::max(std::min(ax, bx), std::min(ay, by)), std::max(std::min(az, bz), tn[i]));
    const float t1 = std::min(std::min(std::max(ax, bx), std::max(ay, by)), std::min(std::max(az, bz), tf[i]));
    const bool hit = t0 <= t1;
    if constexpr (WithT) t[i] = hit ? t0 : kInf;
    status[i] = hit ? 1 : 0;
  }
}
}  // namespace

void plain_slab_rays(const RayBatch& rays, const Box& box, float* t, std::int32_t* status) {
  const std::size_t n = rays.padded_size();
  if (t != nullptr)
    slab_rays_loop<true>(n, rays.org(0), rays.org(1), rays.org(2), rays.dir(0), rays.dir(1), rays.dir(2),
                         rays.tnear(), rays.tfar(), box, t, status);
  else
    slab_rays_loop<false>(n, rays.org(0), rays.org(1), rays.org(2), rays.dir(0), rays.dir(1), rays.dir(2),
                          rays.tnear(), rays.tfar(), box, t, status);
}

using native::finite_ray;
using native::read_dir;

namespace {
// plain_slab_rays' loop with the first L obligations of box.slab's contract (baseline.h
// SlabObligation), each written the plain way and left to the auto-vectorizer.
template <int L>
void slab_obliged_loop(std::size_t n, const float* __restrict ox, const float* __restrict oy,
                       const float* __restrict oz, const float* __restrict dx, const float* __restrict dy,
                       const float* __restrict dz, const float* __restrict tn, const float* __restrict tf,
                       const Box box, float* __restrict t, float* __restrict t_exit, std::int32_t* __restrict status) {
  const float lx = box.lo.x, ly = box.lo.y, lz = box.lo.z;
  const float hx = box.hi.x, hy = box.hi.y, hz = box.hi.z;
  constexpr float kBig = 0x1p64f;
  for (std::size_t i = 0; i < n; ++i) {
    float ix = 1.0f / dx[i], iy = 1.0f / dy[i], iz = 1.0f / dz[i];
    if constexpr (L >= 4) {
      // A zero direction component gives no 0·inf = NaN: 1/d clamped to ±2^64.
      ix = std::fabs(ix) > kBig ? std::copysign(kBig, ix) : ix;
      iy = std::fabs(iy) > kBig ? std::copysign(kBig, iy) : iy;
      iz = std::fabs(iz) > kBig ? std::copysign(kBig, iz) : iz;
    }
    const float ax = (lx - ox[i]) * ix, bx = (hx - ox[i]) * ix;
    const float ay = (ly - oy[i]) * iy, by = (hy - oy[i]) * iy;
    const float az = (lz - oz[i]) * iz, bz = (hz - oz[i]) * iz;
    const float t0 = std::max(std::max(std::min(ax, bx), std::min(ay, by)), std::max(std::min(az, bz), tn[i]));
    const float t1 = std::min(std::min(std::max(ax, bx), std::max(ay, by)), std::min(std::max(az, bz), tf[i]));
    bool valid = true;
    if constexpr (L >= 1)
      valid = finite_ray(ox[i], oy[i], oz[i], dx[i], dy[i], dz[i], tn[i], tf[i]);
    const bool hit = valid & (t0 <= t1);
    t[i] = hit ? t0 : kInf;
    if constexpr (L >= 3) t_exit[i] = hit ? t1 : kInf;
    if constexpr (L >= 2) status[i] = valid ? (hit ? 1 : 0) : -1;
    else status[i] = hit ? 1 : 0;
  }
}
}  // namespace

void plain_slab_obliged_rays(const RayBatch& rays, const Box& box, SlabObligation upto, float* t, float* t_exit,
                             std::int32_t* status) {
  const std::size_t n = rays.padded_size();
  const float *ox = rays.org(0), *oy = rays.org(1), *oz = rays.org(2);
  const float *dx = rays.dir(0), *dy = rays.dir(1), *dz = rays.dir(2);
  switch (upto) {
    case SlabObligation::kNone: return slab_obliged_loop<0>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), box, t, t_exit, status);
    case SlabObligation::kInvalidMiss: return slab_obliged_loop<1>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), box, t, t_exit, status);
    case SlabObligation::kInvalidStatus: return slab_obliged_loop<2>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), box, t, t_exit, status);
    case SlabObligation::kExit: return slab_obliged_loop<3>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), box, t, t_exit, status);
    case SlabObligation::kZeroDirection: return slab_obliged_loop<4>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), box, t, t_exit, status);
  }
}

NearestBox plain_slab_boxes(const Ray& ray, const BoxArray& boxes) {
  const std::size_t n = boxes.padded_size();
  const float* __restrict lx = boxes.lo[0].data();
  const float* __restrict ly = boxes.lo[1].data();
  const float* __restrict lz = boxes.lo[2].data();
  const float* __restrict hx = boxes.hi[0].data();
  const float* __restrict hy = boxes.hi[1].data();
  const float* __restrict hz = boxes.hi[2].data();
  const float ox = ray.org.x, oy = ray.org.y, oz = ray.org.z;
  const float ix = 1.0f / ray.dir.x, iy = 1.0f / ray.dir.y, iz = 1.0f / ray.dir.z;
  const float tn = ray.tnear, tf = ray.tfar;
  // Two passes keep the first loop free of the loop-carried argmin, so it vectorizes; the second
  // is a short reduction over at most a few hundred floats.
  constexpr std::size_t kChunk = 256;
  alignas(64) float entry[kChunk];
  NearestBox best{-1, kInf};
  for (std::size_t base = 0; base < n; base += kChunk) {
    const std::size_t m = std::min(kChunk, n - base);
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t k = base + j;
      const float ax = (lx[k] - ox) * ix, bx = (hx[k] - ox) * ix;
      const float ay = (ly[k] - oy) * iy, by = (hy[k] - oy) * iy;
      const float az = (lz[k] - oz) * iz, bz = (hz[k] - oz) * iz;
      const float t0 = std::max(std::max(std::min(ax, bx), std::min(ay, by)), std::max(std::min(az, bz), tn));
      const float t1 = std::min(std::min(std::max(ax, bx), std::max(ay, by)), std::min(std::max(az, bz), tf));
      entry[j] = t0 <= t1 ? t0 : kInf;
    }
    for (std::size_t j = 0; j < m; ++j)
      if (entry[j] < best.t) best = {static_cast<std::int32_t>(base + j), entry[j]};
  }
  if (best.index < 0) best.t = 0.0f;
  return best;
}

void plain_slab_block(const Ray& ray, const BoxArray& boxes, float* t, std::uint32_t* hit_words) {
  const std::size_t n = boxes.padded_size();
  const float* __restrict lx = boxes.lo[0].data();
  const float* __restrict ly = boxes.lo[1].data();
  const float* __restrict lz = boxes.lo[2].data();
  const float* __restrict hx = boxes.hi[0].data();
  const float* __restrict hy = boxes.hi[1].data();
  const float* __restrict hz = boxes.hi[2].data();
  float* __restrict out = t;
  const float ox = ray.org.x, oy = ray.org.y, oz = ray.org.z;
  const float ix = 1.0f / ray.dir.x, iy = 1.0f / ray.dir.y, iz = 1.0f / ray.dir.z;
  const float tn = ray.tnear, tf = ray.tfar;
  // Hit flags go through a buffer so that the slab loop has no loop-carried bit packing and
  // vectorizes; the packing pass is the plain-C++ way to build the words. The flags are 32-bit like
  // the floats: with bytes GCC picks 64 lanes per vector iteration, and blocks of fewer than 64
  // boxes ran the scalar epilogue.
  constexpr std::size_t kChunk = 256;
  alignas(64) std::uint32_t hit[kChunk];
  for (std::size_t w = 0; w < (n + 31) / 32; ++w) hit_words[w] = 0;
  for (std::size_t base = 0; base < n; base += kChunk) {
    const std::size_t m = std::min(kChunk, n - base);
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t k = base + j;
      const float ax = (lx[k] - ox) * ix, bx = (hx[k] - ox) * ix;
      const float ay = (ly[k] - oy) * iy, by = (hy[k] - oy) * iy;
      const float az = (lz[k] - oz) * iz, bz = (hz[k] - oz) * iz;
      const float t0 = std::max(std::max(std::min(ax, bx), std::min(ay, by)), std::max(std::min(az, bz), tn));
      const float t1 = std::min(std::min(std::max(ax, bx), std::max(ay, by)), std::min(std::max(az, bz), tf));
      const bool h = t0 <= t1;
      out[k] = h ? t0 : 0.0f;
      hit[j] = h ? 1 : 0;
    }
    for (std::size_t j = 0; j < m; ++j)
      hit_words[(base + j) / 32] |= static_cast<std::uint32_t>(hit[j]) << ((base + j) % 32);
  }
}

namespace {

// Output modes of the Möller loops: each compiles to its own loop with only its stores.
enum MollerMode { kStatusOnly, kWithT, kAllFields };

// The per-triangle constants of the textbook test (hoisted out of the ray loop).
struct MollerTri {
  float v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z, nx, ny, nz;
};

MollerTri moller_tri(const Triangle& tri) {
  MollerTri c;
  c.v0x = tri.v0.x, c.v0y = tri.v0.y, c.v0z = tri.v0.z;
  c.e1x = tri.v1.x - tri.v0.x, c.e1y = tri.v1.y - tri.v0.y, c.e1z = tri.v1.z - tri.v0.z;
  c.e2x = tri.v2.x - tri.v0.x, c.e2y = tri.v2.y - tri.v0.y, c.e2z = tri.v2.z - tri.v0.z;
  c.nx = c.e1y * c.e2z - c.e1z * c.e2y;
  c.ny = c.e1z * c.e2x - c.e1x * c.e2z;
  c.nz = c.e1x * c.e2y - c.e1y * c.e2x;
  return c;
}

struct MollerHit {
  bool hit;
  float t, u, v;
};

// Möller & Trumbore 1997, the paper's code without the ε cut-off: one division per ray.
inline MollerHit moller(const MollerTri& c, float ox, float oy, float oz, float dx, float dy, float dz, float tn,
                        float tf) {
  const float px = dy * c.e2z - dz * c.e2y, py = dz * c.e2x - dx * c.e2z, pz = dx * c.e2y - dy * c.e2x;
  const float det = c.e1x * px + c.e1y * py + c.e1z * pz;
  const float inv = 1.0f / det;
  const float sx = ox - c.v0x, sy = oy - c.v0y, sz = oz - c.v0z;
  const float u = (sx * px + sy * py + sz * pz) * inv;
  const float qx = sy * c.e1z - sz * c.e1y, qy = sz * c.e1x - sx * c.e1z, qz = sx * c.e1y - sy * c.e1x;
  const float v = (dx * qx + dy * qy + dz * qz) * inv;
  const float t = (c.e2x * qx + c.e2y * qy + c.e2z * qz) * inv;
  // `&` rather than `&&`: the same test without branches, which GCC's if-conversion needs to
  // vectorize the loops (with `&&` only some of them were).
  const bool hit = (det != 0.0f) & (u >= 0.0f) & (v >= 0.0f) & (u + v <= 1.0f) & (t >= tn) & (t <= tf);
  return {hit, t, u, v};
}

// In the loops below every array is a __restrict parameter of the loop function itself: GCC
// honours restrict on parameters, not on pointers copied out of a struct, and without it the loops
// need run-time alias checks, which the quad loop has too many of to be vectorized at all.
template <MollerMode Mode>
[[gnu::noinline]] void moller_rays_loop(std::size_t n, const float* __restrict ox, const float* __restrict oy,
                                        const float* __restrict oz, const float* __restrict dx,
                                        const float* __restrict dy, const float* __restrict dz,
                                        const float* __restrict tn, const float* __restrict tf, const MollerTri c,
                                        std::int32_t* __restrict status, float* __restrict t, float* __restrict u,
                                        float* __restrict v, float* __restrict nx, float* __restrict ny,
                                        float* __restrict nz) {
  for (std::size_t i = 0; i < n; ++i) {
    const MollerHit h = moller(c, ox[i], oy[i], oz[i], dx[i], dy[i], dz[i], tn[i], tf[i]);
    status[i] = h.hit ? 1 : 0;
    if constexpr (Mode != kStatusOnly) t[i] = h.hit ? h.t : kInf;
    if constexpr (Mode == kAllFields) {
      u[i] = h.hit ? h.u : 0.0f;
      v[i] = h.hit ? h.v : 0.0f;
      nx[i] = h.hit ? c.nx : 0.0f;
      ny[i] = h.hit ? c.ny : 0.0f;
      nz[i] = h.hit ? c.nz : 0.0f;
    }
  }
}

template <MollerMode Mode>
[[gnu::noinline]] void moller_quad_loop(std::size_t n, const float* __restrict ox, const float* __restrict oy,
                                        const float* __restrict oz, const float* __restrict dx,
                                        const float* __restrict dy, const float* __restrict dz,
                                        const float* __restrict tn, const float* __restrict tf, const MollerTri c0,
                                        const MollerTri c1, std::int32_t* __restrict status, float* __restrict t,
                                        float* __restrict u, float* __restrict v, float* __restrict nx,
                                        float* __restrict ny, float* __restrict nz) {
  for (std::size_t i = 0; i < n; ++i) {
    const MollerHit h0 = moller(c0, ox[i], oy[i], oz[i], dx[i], dy[i], dz[i], tn[i], tf[i]);
    const MollerHit h1 = moller(c1, ox[i], oy[i], oz[i], dx[i], dy[i], dz[i], tn[i], tf[i]);
    // Ties go to half 0. The int status and the split selects are the forms GCC's if-conversion
    // takes (nested selects on `hit` left some of the three loops scalar).
    const bool second = h1.hit & (!h0.hit | (h1.t < h0.t));
    status[i] = static_cast<std::int32_t>(h0.hit) | static_cast<std::int32_t>(h1.hit);
    if constexpr (Mode != kStatusOnly) {
      const float ts = second ? h1.t : h0.t;
      t[i] = (h0.hit | h1.hit) ? ts : kInf;
    }
    if constexpr (Mode == kAllFields) {
      u[i] = second ? h1.u : (h0.hit ? h0.u : 0.0f);
      v[i] = second ? h1.v : (h0.hit ? h0.v : 0.0f);
      nx[i] = second ? c1.nx : (h0.hit ? c0.nx : 0.0f);
      ny[i] = second ? c1.ny : (h0.hit ? c0.ny : 0.0f);
      nz[i] = second ? c1.nz : (h0.hit ? c0.nz : 0.0f);
    }
  }
}

}  // namespace

void plain_moller_rays(const RayBatch& rays, const Triangle& tri, const PlainTriangleOut& o) {
  const MollerTri c = moller_tri(tri);
  const auto run = [&](auto loop, float* t, float* u, float* v, float* const (&ng)[3]) {
    loop(rays.padded_size(), rays.org(0), rays.org(1), rays.org(2), rays.dir(0), rays.dir(1), rays.dir(2), rays.tnear(),
         rays.tfar(), c, o.status, t, u, v, ng[0], ng[1], ng[2]);
  };
  if (o.u != nullptr) run(moller_rays_loop<kAllFields>, o.t, o.u, o.v, o.ng);
  else if (o.t != nullptr) run(moller_rays_loop<kWithT>, o.t, nullptr, nullptr, o.ng);
  else run(moller_rays_loop<kStatusOnly>, nullptr, nullptr, nullptr, o.ng);
}

namespace {
// plain_moller_rays' loop (t and status) with the first L obligations of triangle.moller's contract
// (baseline.h MollerObligation), each written the plain way and left to the auto-vectorizer.
template <int L>
[[gnu::noinline]] void moller_obliged_loop(std::size_t n, const float* __restrict ox, const float* __restrict oy,
                                           const float* __restrict oz, const float* __restrict dx,
                                           const float* __restrict dy, const float* __restrict dz,
                                           const float* __restrict tn, const float* __restrict tf, const MollerTri c,
                                           float* __restrict t, std::int32_t* __restrict id,
                                           std::int32_t* __restrict sub, std::int32_t* __restrict status) {
  for (std::size_t i = 0; i < n; ++i) {
    // From level 4 on, subnormal direction components read as zeros (semantics.md).
    const float x = read_dir<L >= 4>(dx[i]), y = read_dir<L >= 4>(dy[i]), z = read_dir<L >= 4>(dz[i]);
    const MollerHit h = moller(c, ox[i], oy[i], oz[i], x, y, z, tn[i], tf[i]);
    bool valid = true;
    if constexpr (L >= 1)
      valid = finite_ray(ox[i], oy[i], oz[i], dx[i], dy[i], dz[i], tn[i], tf[i]);
    // The textbook test already keeps a hit's t inside [tnear, tfar] and turns an overflowing
    // determinant into NaN barycentrics, a miss: those promises of the kernel cost it nothing here.
    native::put_moller_level<L>(i, valid, valid & h.hit, h.t, t, id, sub, status);
  }
}
}  // namespace

void plain_moller_obliged_rays(const RayBatch& rays, const Triangle& tri, MollerObligation upto, float* t,
                               std::int32_t* id, std::int32_t* sub, std::int32_t* status) {
  const MollerTri c = moller_tri(tri);
  native::with_moller_level(upto, [&]<int L>() {
    moller_obliged_loop<L>(rays.padded_size(), rays.org(0), rays.org(1), rays.org(2), rays.dir(0), rays.dir(1),
                           rays.dir(2), rays.tnear(), rays.tfar(), c, t, id, sub, status);
  });
}

void plain_moller_quad_rays(const RayBatch& rays, const Quad& quad, const PlainTriangleOut& o) {
  const MollerTri c0 = moller_tri(quad_half(quad, 0)), c1 = moller_tri(quad_half(quad, 1));
  const auto run = [&](auto loop, float* t, float* u, float* v, float* const (&ng)[3]) {
    loop(rays.padded_size(), rays.org(0), rays.org(1), rays.org(2), rays.dir(0), rays.dir(1), rays.dir(2), rays.tnear(),
         rays.tfar(), c0, c1, o.status, t, u, v, ng[0], ng[1], ng[2]);
  };
  if (o.u != nullptr) run(moller_quad_loop<kAllFields>, o.t, o.u, o.v, o.ng);
  else if (o.t != nullptr) run(moller_quad_loop<kWithT>, o.t, nullptr, nullptr, o.ng);
  else run(moller_quad_loop<kStatusOnly>, nullptr, nullptr, nullptr, o.ng);
}

namespace {

// One chunk of the block loop; every array a __restrict parameter (see moller_rays_loop).
[[gnu::noinline]] void moller_block_chunk(std::size_t m, const float* __restrict ax, const float* __restrict ay,
                                          const float* __restrict az, const float* __restrict bx,
                                          const float* __restrict by, const float* __restrict bz,
                                          const float* __restrict cx, const float* __restrict cy,
                                          const float* __restrict cz, const Ray ray, float* __restrict out,
                                          std::uint32_t* __restrict hit) {
  const float ox = ray.org.x, oy = ray.org.y, oz = ray.org.z;
  const float dx = ray.dir.x, dy = ray.dir.y, dz = ray.dir.z;
  const float tn = ray.tnear, tf = ray.tfar;
  for (std::size_t k = 0; k < m; ++k) {
    MollerTri c{};
    c.v0x = ax[k], c.v0y = ay[k], c.v0z = az[k];
    c.e1x = bx[k] - ax[k], c.e1y = by[k] - ay[k], c.e1z = bz[k] - az[k];
    c.e2x = cx[k] - ax[k], c.e2y = cy[k] - ay[k], c.e2z = cz[k] - az[k];
    const MollerHit h = moller(c, ox, oy, oz, dx, dy, dz, tn, tf);
    out[k] = h.hit ? h.t : 0.0f;
    hit[k] = h.hit ? 1 : 0;
  }
}

}  // namespace

void plain_moller_block(const Ray& ray, const TriangleArray& tris, float* t, std::uint32_t* hit_words) {
  const std::size_t n = tris.padded_size();
  // As in plain_slab_block: 32-bit hit flags through a buffer so the test loop vectorizes.
  constexpr std::size_t kChunk = 256;
  alignas(64) std::uint32_t hit[kChunk];
  for (std::size_t w = 0; w < (n + 31) / 32; ++w) hit_words[w] = 0;
  for (std::size_t base = 0; base < n; base += kChunk) {
    const std::size_t m = std::min(kChunk, n - base);
    auto at = [&](int vertex, int axis) { return tris.v[vertex][axis].data() + base; };
    moller_block_chunk(m, at(0, 0), at(0, 1), at(0, 2), at(1, 0), at(1, 1), at(1, 2), at(2, 0), at(2, 1), at(2, 2), ray,
                       t + base, hit);
    for (std::size_t j = 0; j < m; ++j)
      hit_words[(base + j) / 32] |= hit[j] << ((base + j) % 32);
  }
}

namespace {

enum SphereMode { kSphereStatus, kSphereT, kSphereNormal };

template <SphereMode Mode>
void sphere_rays_loop(std::size_t n, const float* __restrict ox, const float* __restrict oy,
                      const float* __restrict oz, const float* __restrict dx, const float* __restrict dy,
                      const float* __restrict dz, const float* __restrict tn, const float* __restrict tf,
                      const Sphere sp, std::int32_t* __restrict status, float* __restrict t, float* __restrict nx,
                      float* __restrict ny, float* __restrict nz) {
  const float cx = sp.center.x, cy = sp.center.y, cz = sp.center.z, r = sp.radius, r2 = r * r, inv_r = 1.0f / r;
  for (std::size_t i = 0; i < n; ++i) {
    const float fx = ox[i] - cx, fy = oy[i] - cy, fz = oz[i] - cz;
    const float a = dx[i] * dx[i] + dy[i] * dy[i] + dz[i] * dz[i];
    const float b = 2.0f * (fx * dx[i] + fy * dy[i] + fz * dz[i]);
    const float c = (fx * fx + fy * fy + fz * fz) - r2;
    const float disc = b * b - 4.0f * a * c;
    const float root = std::sqrt(std::max(disc, 0.0f));
    const float t0 = (-b - root) / (2.0f * a), t1 = (-b + root) / (2.0f * a);
    const float th = t0 >= tn[i] ? t0 : t1;
    const bool hit = (disc >= 0.0f) & (th >= tn[i]) & (th <= tf[i]);  // & as in planar_rays_loop
    status[i] = hit ? 1 : 0;
    if constexpr (Mode != kSphereStatus) t[i] = hit ? th : kInf;
    if constexpr (Mode == kSphereNormal) {
      nx[i] = hit ? (fx + th * dx[i]) * inv_r : 0.0f;
      ny[i] = hit ? (fy + th * dy[i]) * inv_r : 0.0f;
      nz[i] = hit ? (fz + th * dz[i]) * inv_r : 0.0f;
    }
  }
}

}  // namespace

namespace {
// sphere_rays_loop (t and status) with the first L obligations of sphere.naive's contract
// (baseline.h SphereObligation), each written the plain way and left to the auto-vectorizer.
template <int L>
[[gnu::noinline]] void sphere_obliged_loop(std::size_t n, const float* __restrict ox, const float* __restrict oy,
                                           const float* __restrict oz, const float* __restrict dx,
                                           const float* __restrict dy, const float* __restrict dz,
                                           const float* __restrict tn, const float* __restrict tf, const Sphere sp,
                                           float* __restrict t, std::int32_t* __restrict id,
                                           std::int32_t* __restrict sub, std::int32_t* __restrict status) {
  const float cx = sp.center.x, cy = sp.center.y, cz = sp.center.z, r2 = sp.radius * sp.radius;
  for (std::size_t i = 0; i < n; ++i) {
    // From level 4 on, subnormal direction components read as zeros (semantics.md).
    const float x = read_dir<L >= 4>(dx[i]), y = read_dir<L >= 4>(dy[i]), z = read_dir<L >= 4>(dz[i]);
    const float fx = ox[i] - cx, fy = oy[i] - cy, fz = oz[i] - cz;
    const float a = x * x + y * y + z * z;
    const float b = 2.0f * (fx * x + fy * y + fz * z);
    const float c = (fx * fx + fy * fy + fz * fz) - r2;
    const float disc = b * b - 4.0f * a * c;
    const float root = std::sqrt(std::max(disc, 0.0f));
    const float t0 = (-b - root) / (2.0f * a), t1 = (-b + root) / (2.0f * a);
    const bool first = t0 >= tn[i];
    const float th = first ? t0 : t1;
    bool real = disc >= 0.0f;
    // A direction so short that d·d underflows, and coefficients that overflow, miss.
    if constexpr (L >= 4)
      real = real & (a >= 0x1p-126f) & (((a * 0.0f + b * 0.0f) + (c * 0.0f + disc * 0.0f)) == 0.0f);
    bool valid = true;
    if constexpr (L >= 1)
      valid = finite_ray(ox[i], oy[i], oz[i], dx[i], dy[i], dz[i], tn[i], tf[i]);
    const bool hit = valid & real & (th >= tn[i]) & (th <= tf[i]);
    t[i] = hit ? th : kInf;
    if constexpr (L >= 3) {
      id[i] = hit ? 0 : -1;
      sub[i] = hit ? (first ? 0 : 1) : -1;
    }
    if constexpr (L >= 2) status[i] = valid ? (hit ? 1 : 0) : -1;
    else status[i] = hit ? 1 : 0;
  }
}
}  // namespace

void plain_sphere_obliged_rays(const RayBatch& rays, const Sphere& sphere, SphereObligation upto, float* t,
                               std::int32_t* id, std::int32_t* sub, std::int32_t* status) {
  const auto run = [&](auto loop) {
    loop(rays.padded_size(), rays.org(0), rays.org(1), rays.org(2), rays.dir(0), rays.dir(1), rays.dir(2), rays.tnear(),
         rays.tfar(), sphere, t, id, sub, status);
  };
  switch (upto) {
    case SphereObligation::kNone: return run(sphere_obliged_loop<0>);
    case SphereObligation::kInvalidMiss: return run(sphere_obliged_loop<1>);
    case SphereObligation::kInvalidStatus: return run(sphere_obliged_loop<2>);
    case SphereObligation::kIdSub: return run(sphere_obliged_loop<3>);
    case SphereObligation::kFiniteCoefficients: return run(sphere_obliged_loop<4>);
  }
}

void plain_sphere_rays(const RayBatch& rays, const Sphere& sphere, const PlainSphereOut& out) {
  const std::size_t n = rays.padded_size();
  const float *ox = rays.org(0), *oy = rays.org(1), *oz = rays.org(2);
  const float *dx = rays.dir(0), *dy = rays.dir(1), *dz = rays.dir(2);
  if (out.ng[0] != nullptr)
    sphere_rays_loop<kSphereNormal>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), sphere, out.status, out.t,
                                    out.ng[0], out.ng[1], out.ng[2]);
  else if (out.t != nullptr)
    sphere_rays_loop<kSphereT>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), sphere, out.status, out.t,
                               nullptr, nullptr, nullptr);
  else
    sphere_rays_loop<kSphereStatus>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), sphere, out.status,
                                    nullptr, nullptr, nullptr, nullptr);
}

namespace {

// One chunk of the sphere block loop; every array a __restrict parameter (see moller_rays_loop).
[[gnu::noinline]] void sphere_block_chunk(std::size_t m, const float* __restrict cx, const float* __restrict cy,
                                          const float* __restrict cz, const float* __restrict rad, const Ray ray,
                                          float* __restrict out, std::uint32_t* __restrict hit) {
  const float ox = ray.org.x, oy = ray.org.y, oz = ray.org.z;
  const float dx = ray.dir.x, dy = ray.dir.y, dz = ray.dir.z;
  const float tn = ray.tnear, tf = ray.tfar;
  const float a = dx * dx + dy * dy + dz * dz;
  for (std::size_t k = 0; k < m; ++k) {
    const float fx = ox - cx[k], fy = oy - cy[k], fz = oz - cz[k];
    const float b = 2.0f * (fx * dx + fy * dy + fz * dz);
    const float c = (fx * fx + fy * fy + fz * fz) - rad[k] * rad[k];
    const float disc = b * b - 4.0f * a * c;
    const float root = std::sqrt(std::max(disc, 0.0f));
    const float t0 = (-b - root) / (2.0f * a), t1 = (-b + root) / (2.0f * a);
    const float th = t0 >= tn ? t0 : t1;
    const bool h = (disc >= 0.0f) & (th >= tn) & (th <= tf);
    out[k] = h ? th : 0.0f;
    hit[k] = h ? 1 : 0;
  }
}

}  // namespace

void plain_sphere_block(const Ray& ray, const SphereArray& spheres, float* t, std::uint32_t* hit_words) {
  const std::size_t n = spheres.padded_size();
  // As in plain_slab_block: 32-bit hit flags through a buffer so the test loop vectorizes.
  constexpr std::size_t kChunk = 256;
  alignas(64) std::uint32_t hit[kChunk];
  for (std::size_t w = 0; w < (n + 31) / 32; ++w) hit_words[w] = 0;
  for (std::size_t base = 0; base < n; base += kChunk) {
    const std::size_t m = std::min(kChunk, n - base);
    sphere_block_chunk(m, spheres.c[0].data() + base, spheres.c[1].data() + base, spheres.c[2].data() + base,
                       spheres.r.data() + base, ray, t + base, hit);
    for (std::size_t j = 0; j < m; ++j)
      hit_words[(base + j) / 32] |= hit[j] << ((base + j) % 32);
  }
}

namespace {

// The disk or plane loop: kDiskShape tests the radius too. `nd` is n/|n| (the reported normal).
template <SphereMode Mode, bool kDiskShape>
void planar_rays_loop(std::size_t n, const float* __restrict ox, const float* __restrict oy,
                      const float* __restrict oz, const float* __restrict dx, const float* __restrict dy,
                      const float* __restrict dz, const float* __restrict tn, const float* __restrict tf,
                      const glm::vec3 nn, const float offset, const glm::vec3 c, const float r2,
                      std::int32_t* __restrict status, float* __restrict t, float* __restrict nx,
                      float* __restrict ny, float* __restrict nz) {
  const float inv_len = 1.0f / std::sqrt(nn.x * nn.x + nn.y * nn.y + nn.z * nn.z);
  const float ux = nn.x * inv_len, uy = nn.y * inv_len, uz = nn.z * inv_len;
  for (std::size_t i = 0; i < n; ++i) {
    const float denom = nn.x * dx[i] + nn.y * dy[i] + nn.z * dz[i];
    const float th = (offset - (nn.x * ox[i] + nn.y * oy[i] + nn.z * oz[i])) / denom;
    // Bitwise & on the comparisons: with && GCC 12 vectorizes the status-only loop poorly.
    bool hit = (th >= tn[i]) & (th <= tf[i]);
    if constexpr (kDiskShape) {
      const float px = ox[i] + th * dx[i] - c.x, py = oy[i] + th * dy[i] - c.y, pz = oz[i] + th * dz[i] - c.z;
      hit = hit & (px * px + py * py + pz * pz <= r2);
    }
    status[i] = hit ? 1 : 0;
    if constexpr (Mode != kSphereStatus) t[i] = hit ? th : kInf;
    if constexpr (Mode == kSphereNormal) {
      nx[i] = hit ? ux : 0.0f;
      ny[i] = hit ? uy : 0.0f;
      nz[i] = hit ? uz : 0.0f;
    }
  }
}

template <bool kDiskShape>
void plain_planar_rays(const RayBatch& rays, const glm::vec3& nn, float offset, const glm::vec3& c, float r2,
                       const PlainSphereOut& out) {
  const std::size_t n = rays.padded_size();
  const float *ox = rays.org(0), *oy = rays.org(1), *oz = rays.org(2);
  const float *dx = rays.dir(0), *dy = rays.dir(1), *dz = rays.dir(2);
  if (out.ng[0] != nullptr)
    planar_rays_loop<kSphereNormal, kDiskShape>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), nn, offset, c,
                                                r2, out.status, out.t, out.ng[0], out.ng[1], out.ng[2]);
  else if (out.t != nullptr)
    planar_rays_loop<kSphereT, kDiskShape>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), nn, offset, c, r2,
                                           out.status, out.t, nullptr, nullptr, nullptr);
  else
    planar_rays_loop<kSphereStatus, kDiskShape>(n, ox, oy, oz, dx, dy, dz, rays.tnear(), rays.tfar(), nn, offset, c,
                                                r2, out.status, nullptr, nullptr, nullptr, nullptr);
}

}  // namespace

void plain_disk_rays(const RayBatch& rays, const Disk& disk, const PlainSphereOut& out) {
  const glm::vec3& n = disk.normal;
  const float offset = n.x * disk.center.x + n.y * disk.center.y + n.z * disk.center.z;
  plain_planar_rays<true>(rays, n, offset, disk.center, disk.radius * disk.radius, out);
}

void plain_plane_rays(const RayBatch& rays, const Plane& plane, const PlainSphereOut& out) {
  plain_planar_rays<false>(rays, plane.normal, plane.offset, glm::vec3(0.0f), 0.0f, out);
}

void stream_probe(const RayBatch& rays, float* out_f, std::int32_t* out_i) {
  // The roof the kernels are held to, not a baseline: its stores are non-temporal like the
  // kernels' on batches of kStreamingStoreRays or more (dispatch.h), so that neither side reads
  // an output line before writing it. Lanes of the widest vector this TU is compiled for; the sum
  // is the same expression in every lane and at every width.
  const std::size_t n = rays.padded_size();
  const float* ox = rays.org(0);
  const float* oy = rays.org(1);
  const float* oz = rays.org(2);
  const float* dx = rays.dir(0);
  const float* dy = rays.dir(1);
  const float* dz = rays.dir(2);
  const float* tn = rays.tnear();
  const float* tf = rays.tfar();
#if defined(__AVX512F__)
  for (std::size_t i = 0; i < n; i += 16) {
    const __m512 s = _mm512_add_ps(
        _mm512_add_ps(_mm512_add_ps(_mm512_load_ps(ox + i), _mm512_load_ps(oy + i)),
                      _mm512_add_ps(_mm512_load_ps(oz + i), _mm512_load_ps(dx + i))),
        _mm512_add_ps(_mm512_add_ps(_mm512_load_ps(dy + i), _mm512_load_ps(dz + i)),
                      _mm512_add_ps(_mm512_load_ps(tn + i), _mm512_load_ps(tf + i))));
    _mm512_stream_ps(out_f + i, s);
    const __mmask16 pos = _mm512_cmp_ps_mask(s, _mm512_setzero_ps(), _CMP_GT_OQ);
    _mm512_stream_si512(reinterpret_cast<__m512i*>(out_i + i), _mm512_maskz_set1_epi32(pos, 1));
  }
#elif defined(__AVX2__)
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256 s = _mm256_add_ps(
        _mm256_add_ps(_mm256_add_ps(_mm256_load_ps(ox + i), _mm256_load_ps(oy + i)),
                      _mm256_add_ps(_mm256_load_ps(oz + i), _mm256_load_ps(dx + i))),
        _mm256_add_ps(_mm256_add_ps(_mm256_load_ps(dy + i), _mm256_load_ps(dz + i)),
                      _mm256_add_ps(_mm256_load_ps(tn + i), _mm256_load_ps(tf + i))));
    _mm256_stream_ps(out_f + i, s);
    const __m256i pos = _mm256_castps_si256(_mm256_cmp_ps(s, _mm256_setzero_ps(), _CMP_GT_OQ));
    _mm256_stream_si256(reinterpret_cast<__m256i*>(out_i + i), _mm256_and_si256(pos, _mm256_set1_epi32(1)));
  }
#else
  for (std::size_t i = 0; i < n; i += 4) {
    const __m128 s = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_load_ps(ox + i), _mm_load_ps(oy + i)),
                                           _mm_add_ps(_mm_load_ps(oz + i), _mm_load_ps(dx + i))),
                                _mm_add_ps(_mm_add_ps(_mm_load_ps(dy + i), _mm_load_ps(dz + i)),
                                           _mm_add_ps(_mm_load_ps(tn + i), _mm_load_ps(tf + i))));
    _mm_stream_ps(out_f + i, s);
    const __m128i pos = _mm_castps_si128(_mm_cmpgt_ps(s, _mm_setzero_ps()));
    _mm_stream_si128(reinterpret_cast<__m128i*>(out_i + i), _mm_and_si128(pos, _mm_set1_epi32(1)));
  }
#endif
  _mm_sfence();
}

}  // namespace isect::perf
