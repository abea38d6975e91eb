// isect/perf/roof.h — `isect bench --roof`: the machine's measured compute roof, the rate at which
// one core runs the arithmetic the kernels are written in.
//
// Usage:
//   isect::perf::RoofOptions opt;                 // every supported ISA
//   isect::perf::RoofResult r = isect::perf::run_roof(opt);
//   std::cout << isect::perf::format_roof(r) << isect::perf::roof_json(r).dump(2);
//
// Method (docs/performance.md, "Compute roof"): for each ISA and operation, a loop of
// kRoofChains independent dependency chains of that one operation on the project's own SIMD types
// (vfloat<K>, vdouble<K>, and fmadd() and select() of simd/), compiled in one translation unit per
// ISA with the kernels' flags (perf/src/roof_isa.cpp). Each chain applies the operation to its own
// accumulator; with enough chains the loop runs at the core's issue rate for that operation, not at
// its latency. An operation is one K-wide operation of the type (a vdouble<K> operation at K > 1 is
// two instructions, one per half); lane operations are K times as many. The rates are medians over
// repetitions (perf::measure). They are an upper bound on what any loop written in these
// operations can sustain: a kernel that needs n multiplications per packet of K rays cannot run
// faster than (multiplication rate) / n packets per second, whatever else it does.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "isect/dispatch.h"
#include "isect/perf/timer.h"

namespace isect::perf {

/// The operations timed, each on one type of the SIMD layer.
enum class RoofOp : int {
  kFloatAdd,     ///< vfloat<K> a + c
  kFloatMul,     ///< vfloat<K> a · c
  kFloatMulAdd,  ///< a · c on half the chains, a + c on the other half: both kinds of pipe at once
  kFloatFma,     ///< fmadd(a, c, d): an FMA instruction at K = 8, 16; emulated at K = 1, 4 (simd/)
  kFloatDiv,     ///< vfloat<K> a / c
  kFloatSqrt,    ///< sqrt(a)
  kFloatSelect,  ///< select(m, c, a): a blend
  kDoubleAdd,    ///< vdouble<K> a + c
  kDoubleMul,    ///< vdouble<K> a · c
  kDoubleDiv,    ///< vdouble<K> a / c
};
inline constexpr RoofOp kAllRoofOps[] = {RoofOp::kFloatAdd,    RoofOp::kFloatMul,  RoofOp::kFloatMulAdd,
                                         RoofOp::kFloatFma,    RoofOp::kFloatDiv,  RoofOp::kFloatSqrt,
                                         RoofOp::kFloatSelect, RoofOp::kDoubleAdd, RoofOp::kDoubleMul,
                                         RoofOp::kDoubleDiv};

/// Independent chains per probe loop: enough to cover latency × pipes of every operation above on
/// current x86 cores (four-cycle FMA latency on two pipes needs eight).
inline constexpr int kRoofChains = 12;

/// Operations per round of the probe loop: kRoofChains, except for doubles at K > 1, where a
/// vdouble<K> is two registers and half as many operations make the same kRoofChains independent
/// instruction chains (and fit the register file of every ISA).
constexpr int roof_ops_per_round(RoofOp op, int width) {
  const bool is_double = op == RoofOp::kDoubleAdd || op == RoofOp::kDoubleMul || op == RoofOp::kDoubleDiv;
  return is_double && width > 1 ? kRoofChains / 2 : kRoofChains;
}

/// "float add", "float mul", "float mul+add", "float fma", "float div", "float sqrt", "float select", "double add",
/// "double mul", "double div".
std::string_view roof_op_name(RoofOp op);

/// The probe of one ISA: `iterations` rounds of roof_ops_per_round(op, K) applications of `op`,
/// each chain from 1 (2 for sqrt); returns the sum over the kRoofChains instruction chains of
/// (first lane − 1), exact and the same at every ISA (the caller keeps it, so no chain is dropped). Defined in
/// roof_isa.cpp, once per ISA; I is the Isa as an int. Call only for a supported ISA.
template <int I>
double roof_probe(RoofOp op, std::int64_t iterations);

struct RoofOptions {
  std::vector<Isa> isas;  ///< empty = every supported ISA
  double min_time = 0.1;
  int repetitions = 7;
};

struct RoofRow {
  Isa isa = Isa::kScalar;
  int width = 1;  ///< K
  RoofOp op = RoofOp::kFloatAdd;
  Rate ops_per_s;       ///< K-wide operations per second
  Rate lane_ops_per_s;  ///< ops_per_s × K
};

struct RoofResult {
  RoofOptions options;
  std::vector<RoofRow> rows;  ///< ISA order of kAllIsas, then kAllRoofOps order
};

/// Runs the probes. Throws std::invalid_argument (one line, naming the option) for an unsupported
/// ISA or bad timing options.
RoofResult run_roof(const RoofOptions& options);

/// JSON document: schema "isect.roof/1", options, rows.
nlohmann::json roof_json(const RoofResult& result);

/// Human-readable table: one row per ISA and operation.
std::string format_roof(const RoofResult& result);

}  // namespace isect::perf
