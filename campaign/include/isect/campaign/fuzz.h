// isect/campaign/fuzz.h — agreement campaigns: every (variant, ISA, distribution) cell runs the same
// reproducible cases through the kernel, the exact reference and the Embree oracle, and checks the
// variant's contract.
//
// Cases come from isect::gen (raygen.h): case i is ray i against primitive i / kRaysPerPrimitive, so
// a campaign can be cut into shards (--shard k/n: a contiguous range of primitive blocks) and any
// thread count gives the same counts. Per cell the result holds exact counters and an ulp histogram,
// so merging shards is exact (merge() of the shards equals the unsharded run).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "isect/dispatch.h"
#include "isect/raygen.h"

namespace isect::campaign {

/// Histogram of |ulp| errors: exact bins for 0 … 1023, then one bin per power of two, then NaN/huge.
class UlpHistogram {
 public:
  static constexpr int kExact = 1024;
  static constexpr int kLog = 40;
  void add(std::int64_t ulps);
  void merge(const UlpHistogram& o);
  std::uint64_t count() const { return n_; }
  /// Smallest bin value with at least q of the samples at or below it (q in [0, 1]); 0 when empty.
  std::int64_t quantile(double q) const;
  std::int64_t max() const { return max_; }
  nlohmann::json to_json() const;
  static UlpHistogram from_json(const nlohmann::json& j);
  bool operator==(const UlpHistogram&) const = default;

 private:
  std::array<std::uint64_t, kExact + kLog> bins_{};
  std::uint64_t n_ = 0;
  std::int64_t max_ = 0;
};

/// One (variant, ISA, distribution) cell.
struct CellResult {
  std::string kernel, isa, dist;
  std::uint64_t seed = 0;
  std::uint64_t rays = 0;            ///< cases run
  std::uint64_t invalid_rays = 0;    ///< rays the reference classifies invalid
  std::uint64_t hits = 0;            ///< reference hits (for grids: reference cells)
  std::uint64_t false_hits = 0;      ///< kernel hit, reference miss (grids: cells not in the reference walk)
  std::uint64_t false_misses = 0;    ///< reference hit, kernel miss (grids: reference cells not walked)
  std::uint64_t status_errors = 0;   ///< invalid/valid classification differs from the reference
  std::uint64_t nan_results = 0;     ///< a hit with a NaN t or t outside [tnear, tfar]
  std::uint64_t normal_mismatches = 0;
  UlpHistogram ulp;                  ///< |t − t_exact| in ulps where both hit and t_exact is 0 or ≥ 2^-100
  UlpHistogram uv_ulp;               ///< max(|u − u_exact|, |v − v_exact|) in ulps where both hit (not grids)
  std::uint64_t isa_mismatches = 0;  ///< rays whose results differ in any bit from the scalar width
  bool isa_compared = false;         ///< false for the scalar width itself
  std::uint64_t embree_compared = 0;        ///< rays compared with the Embree oracle (grids: 1 block in 16)
  std::uint64_t embree_mismatches = 0;      ///< hit/miss (or cell list) differs between kernel and Embree
  std::uint64_t embree_ref_sided_kernel = 0;  ///< … of which the exact reference agrees with the kernel
  std::uint64_t embree_ref_sided_embree = 0;  ///< … of which it agrees with Embree
  std::uint64_t embree_unrepresentable = 0;   ///< rays whose primitive Embree cannot hold (not compared)
  std::vector<std::string> broken;   ///< contract clauses that failed (filled by check_contract)
  /// Failing cases (case index, "kind: description" with hex floats): for each kind the
  /// kMaxFailures smallest indices, ordered by index; ready to be frozen as regression tests.
  std::vector<std::pair<std::uint64_t, std::string>> first_failures;
  static constexpr std::size_t kMaxFailures = 5;

  bool contract_held() const { return broken.empty(); }
  void merge(const CellResult& o);
};

struct FuzzOptions {
  std::vector<const Variant*> kernels;  ///< empty: every variant
  std::vector<gen::Dist> dists;         ///< empty: every distribution
  std::vector<Isa> isas;                ///< empty: every supported ISA
  std::uint64_t rays = 100000;          ///< cases per (variant, distribution)
  std::uint64_t seed = 1;
  int threads = 0;                      ///< 0: all cores
  int shard = 0, shards = 1;            ///< this job runs shard `shard` of `shards`
  bool embree = true;                   ///< compare with the Embree oracle
  /// Embree scene flags: RTC_SCENE_FLAG_ROBUST (true) or Embree's default traversal (false). Triangles
  /// and quads are Embree's native geometry, so this also picks its triangle test (docs/embree.md).
  bool embree_robust = true;
  /// Called now and then with (cases done, cases total); may be empty.
  std::function<void(std::uint64_t, std::uint64_t)> progress;
};

struct FuzzReport {
  std::uint64_t seed = 0;
  std::uint64_t rays = 0;
  bool embree_robust = true;      ///< the Embree scene flags the campaign compared with
  int shard = 0, shards = 1;
  std::vector<CellResult> cells;  ///< ordered by kernel, isa, dist
  bool all_held() const;
};

/// Runs the campaign. Throws std::invalid_argument for bad options (unsupported ISA, bad shard).
FuzzReport run_fuzz(const FuzzOptions& options);

/// Fills cell.broken from the variant's contract (and the rules every variant keeps).
void check_contract(const Variant& v, CellResult& cell);

nlohmann::json to_json(const FuzzReport& r);
/// Parses a report written by to_json; throws std::runtime_error naming the field on bad input.
FuzzReport report_from_json(const nlohmann::json& j);
/// Merges shards of one campaign (same seed and rays); throws std::invalid_argument when the shards
/// do not belong together, overlap, or leave a gap.
FuzzReport merge(const std::vector<FuzzReport>& parts);

/// A plain-text table of the cells.
std::string summary_table(const FuzzReport& r);

}  // namespace isect::campaign
