// perf/src/roof_isa.cpp — the compute-roof probe of one ISA (roof.h), compiled once per ISA with
// ISECT_ROOF_ISA = 0 … 3 and the kernels' flags for it (perf/CMakeLists.txt), so that it times the
// instructions the kernels of that ISA are made of.
#include <cstdint>

#include "isect/perf/roof.h"
#include "isect/simd/simd.h"
#include "isect/simd/vdouble.h"

namespace isect::perf {

namespace {

constexpr Isa kIsa = static_cast<Isa>(ISECT_ROOF_ISA);
constexpr int K = kIsa == Isa::kScalar ? 1 : kIsa == Isa::kSse4 ? 4 : kIsa == Isa::kAvx2 ? 8 : 16;
static_assert(kWidthAvailable<K>, "roof_isa.cpp compiled without the flags of its ISA");

using F = vfloat<K>;
using B = vbool<K>;
using D = vdouble<K>;

// An empty asm that claims to read and change x in its register: the compiler can neither fold
// the chains (repeated operations on known values), nor merge scalar chains into vectors, nor drop
// one. It emits no instruction.
ISECT_INLINE void opaque(float& x) { asm volatile("" : "+v"(x)); }
ISECT_INLINE void opaque(double& x) { asm volatile("" : "+v"(x)); }
ISECT_INLINE void opaque(bool& x) { asm volatile("" : "+r"(x)); }
template <class V>
  requires requires(V v) { v.v; }
ISECT_INLINE void opaque(V& x) {
  asm volatile("" : "+v"(x.v));
}
template <int W>
ISECT_INLINE void opaque(vdoubleK<W>& x) {
  asm volatile("" : "+v"(x.lo));
  asm volatile("" : "+v"(x.hi));
}
#if ISECT_HAS_K16
ISECT_INLINE void opaque(vbool16& x) { asm volatile("" : "+k"(x.v)); }
#endif

// The first lane's distance from 1 (both halves' first lanes for a vdouble<K>, K > 1): every chain
// stays close enough to 1 that these differences, and their sums over the chains, are exact, so
// the probe's value does not depend on the order in which the chains are added up.
ISECT_INLINE double first_lane(float x) { return static_cast<double>(x) - 1.0; }
ISECT_INLINE double first_lane(double x) { return x - 1.0; }
template <class V>
ISECT_INLINE double first_lane(const V& x) {
  if constexpr (requires { x.lo; }) return (x.lo[0] - 1.0) + (x.hi[0] - 1.0);
  else return static_cast<double>(extract(x, 0)) - 1.0;
}

// Six or twelve chains on accumulators that start at `start` (with twelve: `step` on six of them,
// `step_b` on the other six); the sum of their first lanes' distances from 1. Named variables, not
// an array: GCC keeps an array of vectors that inline asm reads in memory, and the probe would time
// loads and stores.
template <class V, int kChains, class Step, class StepB>
ISECT_INLINE double run_chains(std::int64_t iterations, V start, Step step, StepB step_b) {
  static_assert(kChains == 6 || kChains == 12);
  V a0 = start, a1 = start, a2 = start, a3 = start, a4 = start, a5 = start;
  V b0 = start, b1 = start, b2 = start, b3 = start, b4 = start, b5 = start;
  for (std::int64_t i = 0; i < iterations; ++i) {
    a0 = step(a0);
    a1 = step(a1);
    a2 = step(a2);
    a3 = step(a3);
    a4 = step(a4);
    a5 = step(a5);
    if constexpr (kChains == 12) {
      b0 = step_b(b0);
      b1 = step_b(b1);
      b2 = step_b(b2);
      b3 = step_b(b3);
      b4 = step_b(b4);
      b5 = step_b(b5);
    }
    opaque(a0);
    opaque(a1);
    opaque(a2);
    opaque(a3);
    opaque(a4);
    opaque(a5);
    if constexpr (kChains == 12) {
      opaque(b0);
      opaque(b1);
      opaque(b2);
      opaque(b3);
      opaque(b4);
      opaque(b5);
    }
  }
  const double a = first_lane(a0) + first_lane(a1) + first_lane(a2) + first_lane(a3) + first_lane(a4) + first_lane(a5);
  if constexpr (kChains == 6) return a;
  else return a + first_lane(b0) + first_lane(b1) + first_lane(b2) + first_lane(b3) + first_lane(b4) + first_lane(b5);
}

// One operation on every chain.
template <class V, int kChains, class Step>
ISECT_INLINE double run_chains(std::int64_t iterations, V start, Step step) {
  return run_chains<V, kChains, Step, Step>(iterations, start, step, step);
}

template <class T>
ISECT_INLINE T opaque_value(T x) {
  opaque(x);
  return x;
}

}  // namespace

template <>
double roof_probe<ISECT_ROOF_ISA>(RoofOp op, std::int64_t iterations) {
  constexpr int kDoubleChains = roof_ops_per_round(RoofOp::kDoubleAdd, K);
  static_assert(roof_ops_per_round(RoofOp::kFloatAdd, K) == kRoofChains);
  // Every chain stays near 1 for the iterations of one call (no overflow, no subnormal): a
  // product or quotient by 1 + 2^-23 (float) or 1 + 2^-52 (double) per step, a sum of 2^-20 per
  // step, an FMA that pulls towards its fixed point, a square root that converges to 1.
  // The constants go through opaque() so that nothing is computed at compile time.
  const F one = opaque_value(F(1.0f)), fc = opaque_value(F(1.0f + 0x1p-23f)), fd = opaque_value(F(0x1p-20f));
  const F fa = opaque_value(F(1.0f - 0x1p-23f));
  const D dc = opaque_value(D(1.0 + 0x1p-52)), dd = opaque_value(D(0x1p-20));
  switch (op) {
    case RoofOp::kFloatAdd:
      return run_chains<F, kRoofChains>(iterations, one, [&](F a) { return a + fd; });
    case RoofOp::kFloatMul:
      return run_chains<F, kRoofChains>(iterations, one, [&](F a) { return a * fc; });
    case RoofOp::kFloatMulAdd:
      return run_chains<F, kRoofChains>(iterations, one, [&](F a) { return a * fc; }, [&](F a) { return a + fd; });
    case RoofOp::kFloatFma:
      return run_chains<F, kRoofChains>(iterations, one, [&](F a) { return fmadd(a, fa, fd); });
    case RoofOp::kFloatDiv:
      return run_chains<F, kRoofChains>(iterations, one, [&](F a) { return a / fc; });
    case RoofOp::kFloatSqrt:
      return run_chains<F, kRoofChains>(iterations, one + one, [&](F a) { return sqrt(a); });
    case RoofOp::kFloatSelect: {
      // A mask the compiler cannot know (every lane true, so each step replaces a by fc). At K = 1
      // it is made opaque again at every step: a bool known to be loop-invariant lets the compiler
      // take the choice out of the loop, and the loop would time register moves. (At K = 16 that
      // would move the mask between k and general registers in every round: a dependency chain
      // that the blends do not have.)
      B m = one < fc;
      opaque(m);
      return run_chains<F, kRoofChains>(iterations, one, [&](F a) {
        if constexpr (K == 1) opaque(m);
        return select(m, fc, a);
      });
    }
    case RoofOp::kDoubleAdd:
      return run_chains<D, kDoubleChains>(iterations, D(1.0), [&](D a) { return a + dd; });
    case RoofOp::kDoubleMul:
      return run_chains<D, kDoubleChains>(iterations, D(1.0), [&](D a) { return a * dc; });
    case RoofOp::kDoubleDiv:
      return run_chains<D, kDoubleChains>(iterations, D(1.0), [&](D a) { return a / dc; });
  }
  return 0.0;
}

}  // namespace isect::perf
