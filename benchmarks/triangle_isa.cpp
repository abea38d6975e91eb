// benchmarks/triangle_isa.cpp — compiled once per ISA (ISECT_BENCH_ISA = 0 … 3, with the flags of
// kernels/CMakeLists.txt) to instantiate the triangle kernels at that ISA's width. Everything lives
// in an anonymous namespace; only triangle_kernels<I>() is exported (see box_kernels.h for why).
#include <limits>

#include "isect/simd/simd.h"
#include "isect/triangle.h"
#include "triangle_kernels.h"

namespace isect::bench {

namespace {

constexpr Isa kIsa = static_cast<Isa>(ISECT_BENCH_ISA);
constexpr int kWidth = kIsa == Isa::kScalar ? 1 : kIsa == Isa::kSse4 ? 4 : kIsa == Isa::kAvx2 ? 8 : 16;
static_assert(kWidthAvailable<kWidth>, "triangle_isa.cpp compiled without the flags of its ISA");
constexpr int K = kWidth;

// The triangle's shape is built once per call, outside the ray loop, as a caller holding one
// triangle would.
template <class Policy, TriangleQuery Q>
void rays_loop(const RaySoA& r, const Triangle& tri, const BaldwinWeberCompact& bw, const TriangleOut& o) {
  using Kernel = typename Policy::template Kernel<K>;
  typename Kernel::Shape s;
  if constexpr (Policy::kPrecomputed) s = broadcast_baldwin_weber<K>(bw);
  else s = kernel_shape<Kernel>(broadcast_triangle<K>(tri));
  const vfloat<K> inf(std::numeric_limits<float>::infinity()), zero(0.0f);
  for (std::size_t i = 0; i < r.padded_size; i += K) {
    const vfloat<K> org[3] = {load<K>(r.org[0] + i), load<K>(r.org[1] + i), load<K>(r.org[2] + i)};
    const vfloat<K> dir[3] = {load<K>(r.dir[0] + i), load<K>(r.dir[1] + i), load<K>(r.dir[2] + i)};
    const typename Kernel::Ray p = Kernel::precompute(make_ray<K>(org, dir, load<K>(r.tnear + i), load<K>(r.tfar + i)));
    if constexpr (Q == TriangleQuery::kAny) {
      // Occlusion needs the decision only: no division.
      const vbool<K> hit = Kernel::test(p, s).hit;
      store<K>(o.status + i, select(hit, vint<K>(1), vint<K>(0)));
    } else {
      const TriangleTestResult<Policy, K> h = triangle_test<Policy, K>(p, s);
      store<K>(o.status + i, select(h.hit, vint<K>(1), vint<K>(0)));
      store<K>(o.t + i, select(h.hit, h.t, inf));
      if constexpr (Q == TriangleQuery::kClosestAll) {
        TriangleFinal<K> f{{zero, zero, zero}, zero, zero};
        if (any(h.hit)) f = triangle_finalize<Policy, K>(p, s, h, kFieldNormal | kFieldUV);
        store<K>(o.u + i, select(h.hit, f.u, zero));
        store<K>(o.v + i, select(h.hit, f.v, zero));
        for (int a = 0; a < 3; ++a) store<K>(o.ng[a] + i, select(h.hit, f.ng[a], zero));
      }
    }
  }
}

template <class Policy>
void rays_one_triangle(const RaySoA& r, const Triangle& tri, const BaldwinWeberCompact& bw, TriangleQuery q,
                       const TriangleOut& o) {
  switch (q) {
    case TriangleQuery::kClosest: return rays_loop<Policy, TriangleQuery::kClosest>(r, tri, bw, o);
    case TriangleQuery::kAny: return rays_loop<Policy, TriangleQuery::kAny>(r, tri, bw, o);
    case TriangleQuery::kClosestAll: return rays_loop<Policy, TriangleQuery::kClosestAll>(r, tri, bw, o);
  }
}

}  // namespace

template <>
TriangleKernels triangle_kernels<kIsa>() {
  TriangleKernels k;
  k.width = K;
  k.rays[0] = &rays_one_triangle<TriangleMoller>;
  k.rays[1] = &rays_one_triangle<TrianglePluecker>;
  k.rays[2] = &rays_one_triangle<TriangleWatertight>;
  k.rays[3] = &rays_one_triangle<TriangleBaldwinWeber>;
  k.rays[4] = &rays_one_triangle<TriangleMollerDouble>;
  return k;
}

}  // namespace isect::bench
