// Plain compiler-vectorized baselines and the streaming-bandwidth probe (see baseline.h).
//
// This TU alone is compiled with -O3 -march=native (and the global -ffp-contract=off); it holds no
// intrinsics on purpose, since its loops are the "what the compiler gives for free" bar. The
// __restrict qualifiers are what lets the auto-vectorizer ignore aliasing between the arrays.
#include <algorithm>
#include <cmath>
#include <limits>

#include "isect/perf/baseline.h"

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
  // Hit flags go through a byte buffer so that the slab loop has no loop-carried bit packing and
  // vectorizes; the packing pass is the plain-C++ way to build the words.
  constexpr std::size_t kChunk = 256;
  alignas(64) std::uint8_t hit[kChunk];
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

void stream_probe(const RayBatch& rays, float* out_f, std::int32_t* out_i) {
  const std::size_t n = rays.padded_size();
  const float* __restrict ox = rays.org(0);
  const float* __restrict oy = rays.org(1);
  const float* __restrict oz = rays.org(2);
  const float* __restrict dx = rays.dir(0);
  const float* __restrict dy = rays.dir(1);
  const float* __restrict dz = rays.dir(2);
  const float* __restrict tn = rays.tnear();
  const float* __restrict tf = rays.tfar();
  float* __restrict of = out_f;
  std::int32_t* __restrict oi = out_i;
  for (std::size_t i = 0; i < n; ++i) {
    const float s = ((ox[i] + oy[i]) + (oz[i] + dx[i])) + ((dy[i] + dz[i]) + (tn[i] + tf[i]));
    of[i] = s;
    oi[i] = s > 0.0f ? 1 : 0;
  }
}

}  // namespace isect::perf
