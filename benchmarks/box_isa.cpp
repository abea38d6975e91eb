// benchmarks/box_isa.cpp — compiled once per ISA (ISECT_BENCH_ISA = 0 … 3, with the flags of
// kernels/CMakeLists.txt) to instantiate the box kernels at that ISA's width. Everything lives in
// an anonymous namespace; only box_kernels<I>() is exported (see box_kernels.h for why).
#include <limits>

#include "box_kernels.h"
#include "isect/box.h"
#include "isect/simd/simd.h"

namespace isect::bench {

namespace {

constexpr Isa kIsa = static_cast<Isa>(ISECT_BENCH_ISA);
constexpr int kWidth = kIsa == Isa::kScalar ? 1 : kIsa == Isa::kSse4 ? 4 : kIsa == Isa::kAvx2 ? 8 : 16;
static_assert(kWidthAvailable<kWidth>, "box_isa.cpp compiled without the flags of its ISA");
constexpr int K = kWidth;

ISECT_INLINE BoxK<K> splat_box(const Box& box) {
  BoxK<K> b;
  b.lo[0] = vfloat<K>(box.lo.x);
  b.lo[1] = vfloat<K>(box.lo.y);
  b.lo[2] = vfloat<K>(box.lo.z);
  b.hi[0] = vfloat<K>(box.hi.x);
  b.hi[1] = vfloat<K>(box.hi.y);
  b.hi[2] = vfloat<K>(box.hi.z);
  return b;
}

template <class Policy, bool WithT>
void rays_loop(const RaySoA& r, const Box& box, float* t, std::int32_t* status) {
  const BoxK<K> b = splat_box(box);
  const vfloat<K> inf(std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < r.padded_size; i += K) {
    const vfloat<K> o[3] = {load<K>(r.org[0] + i), load<K>(r.org[1] + i), load<K>(r.org[2] + i)};
    const vfloat<K> d[3] = {load<K>(r.dir[0] + i), load<K>(r.dir[1] + i), load<K>(r.dir[2] + i)};
    const RayK<K> ray = make_ray<K>(o, d, load<K>(r.tnear + i), load<K>(r.tfar + i));
    const BoxRay<Policy, K> p = precompute_box<Policy, K>(ray);
    const BoxTestResult<K> h = box_test<Policy, K>(p, b);
    if constexpr (WithT) store<K>(t + i, select(h.hit, h.t, inf));
    store<K>(status + i, select(h.hit, vint<K>(1), vint<K>(0)));
  }
}

template <class Policy>
void rays_one_box(const RaySoA& r, const Box& box, float* t, std::int32_t* status) {
  if (t != nullptr) rays_loop<Policy, true>(r, box, t, status);
  else rays_loop<Policy, false>(r, box, t, status);
}

template <class Policy>
perf::NearestBox one_ray_boxes(const Ray& ray, const BoxSoA& boxes) {
  const vfloat<K> o[3] = {vfloat<K>(ray.org.x), vfloat<K>(ray.org.y), vfloat<K>(ray.org.z)};
  const vfloat<K> d[3] = {vfloat<K>(ray.dir.x), vfloat<K>(ray.dir.y), vfloat<K>(ray.dir.z)};
  const RayK<K> rk = make_ray<K>(o, d, vfloat<K>(ray.tnear), vfloat<K>(ray.tfar));
  const BoxRay<Policy, K> p = precompute_box<Policy, K>(rk);
  vfloat<K> best_t(std::numeric_limits<float>::infinity());
  vint<K> best_i(-1);
  for (std::size_t j = 0; j < boxes.padded_size; j += K) {
    BoxK<K> b;
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = load<K>(boxes.lo[a] + j);
      b.hi[a] = load<K>(boxes.hi[a] + j);
    }
    const BoxTestResult<K> h = box_test<Policy, K>(p, b);
    // Strictly closer only: lanes visit boxes in increasing index, so ties keep the smaller one.
    const vbool<K> closer = h.hit & (h.t < best_t);
    best_t = select(closer, h.t, best_t);
    best_i = select(closer, lane_index<K>() + vint<K>(static_cast<std::int32_t>(j)), best_i);
  }
  alignas(64) float ts[K];
  alignas(64) std::int32_t is[K];
  store<K>(ts, best_t);
  store<K>(is, best_i);
  perf::NearestBox out{-1, 0.0f};
  for (int l = 0; l < K; ++l) {
    if (is[l] < 0) continue;
    if (out.index < 0 || ts[l] < out.t || (ts[l] == out.t && is[l] < out.index)) out = {is[l], ts[l]};
  }
  return out;
}

}  // namespace

template <>
BoxKernels box_kernels<kIsa>() {
  BoxKernels k;
  k.width = K;
  k.fast_rays = &rays_one_box<BoxFast>;
  k.robust_rays = &rays_one_box<BoxRobust>;
  k.fast_boxes = &one_ray_boxes<BoxFast>;
  k.robust_boxes = &one_ray_boxes<BoxRobust>;
  return k;
}

}  // namespace isect::bench
