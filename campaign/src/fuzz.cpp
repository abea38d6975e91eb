// Agreement campaigns: kernel vs exact reference vs Embree, per (variant, ISA, distribution).
#include "isect/campaign/fuzz.h"

#include <tbb/combinable.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "isect/embree/oracle.h"
#include "isect/io/describe.h"
#include "isect/raygen_cone.h"
#include "isect/raygen_cylinder.h"
#include "isect/raygen_ellipsoid.h"
#include "isect/raygen_planar.h"
#include "isect/raygen_quadric.h"
#include "isect/raygen_sphere.h"
#include "isect/raygen_triangle.h"
#include "isect/reference.h"

namespace isect::campaign {

// ---------------------------------------------------------------- histogram

void UlpHistogram::add(std::int64_t ulps) {
  if (ulps < 0) ulps = -ulps;
  std::size_t bin;
  if (ulps < kExact) {
    bin = static_cast<std::size_t>(ulps);
  } else {
    int e = 63 - __builtin_clzll(static_cast<unsigned long long>(ulps));  // ≥ 10
    bin = static_cast<std::size_t>(kExact + std::min(e - 10, kLog - 1));
  }
  ++bins_[bin];
  ++n_;
  max_ = std::max(max_, ulps);
}

void UlpHistogram::merge(const UlpHistogram& o) {
  for (std::size_t i = 0; i < bins_.size(); ++i) bins_[i] += o.bins_[i];
  n_ += o.n_;
  max_ = std::max(max_, o.max_);
}

std::int64_t UlpHistogram::quantile(double q) const {
  if (n_ == 0) return 0;
  const double need = q * static_cast<double>(n_);
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (static_cast<double>(seen) >= need && seen > 0) {
      if (i < static_cast<std::size_t>(kExact)) return static_cast<std::int64_t>(i);
      return std::min(max_, std::int64_t{1} << (i - kExact + 10));  // the bin's lower edge, capped by max
    }
  }
  return max_;
}

nlohmann::json UlpHistogram::to_json() const {
  // Sparse: [[bin, count], …] so shards merge exactly.
  nlohmann::json bins = nlohmann::json::array();
  for (std::size_t i = 0; i < bins_.size(); ++i)
    if (bins_[i]) bins.push_back({i, bins_[i]});
  return {{"bins", bins}, {"count", n_}, {"max", max_}};
}

UlpHistogram UlpHistogram::from_json(const nlohmann::json& j) {
  UlpHistogram h;
  for (const auto& b : j.at("bins")) {
    const auto i = b.at(0).get<std::size_t>();
    if (i >= h.bins_.size()) throw std::runtime_error("ulp_histogram: bin index out of range");
    h.bins_[i] = b.at(1).get<std::uint64_t>();
  }
  h.n_ = j.at("count").get<std::uint64_t>();
  h.max_ = j.at("max").get<std::int64_t>();
  return h;
}

// ---------------------------------------------------------------- cells

namespace {
void keep_failures(std::vector<std::pair<std::uint64_t, std::string>>& v);
}  // namespace

void CellResult::merge(const CellResult& o) {
  rays += o.rays;
  invalid_rays += o.invalid_rays;
  hits += o.hits;
  false_hits += o.false_hits;
  false_misses += o.false_misses;
  status_errors += o.status_errors;
  nan_results += o.nan_results;
  normal_mismatches += o.normal_mismatches;
  ulp.merge(o.ulp);
  isa_mismatches += o.isa_mismatches;
  isa_compared = isa_compared || o.isa_compared;
  embree_compared += o.embree_compared;
  embree_mismatches += o.embree_mismatches;
  embree_ref_sided_kernel += o.embree_ref_sided_kernel;
  embree_ref_sided_embree += o.embree_ref_sided_embree;
  embree_unrepresentable += o.embree_unrepresentable;
  uv_ulp.merge(o.uv_ulp);
  first_failures.insert(first_failures.end(), o.first_failures.begin(), o.first_failures.end());
  keep_failures(first_failures);
}

bool FuzzReport::all_held() const {
  return std::all_of(cells.begin(), cells.end(), [](const CellResult& c) { return c.contract_held(); });
}

void check_contract(const Variant& v, CellResult& c) {
  c.broken.clear();
  auto fail = [&](const std::string& what) { c.broken.push_back(what); };
  if (c.status_errors) fail("invalid rays flagged invalid (" + std::to_string(c.status_errors) + " rays differ)");
  if (c.nan_results) fail("hit t finite and inside [tnear, tfar] (" + std::to_string(c.nan_results) + " hits)");
  if (v.contract.never_false_miss && c.false_misses) fail("never_false_miss (" + std::to_string(c.false_misses) + ")");
  if (v.contract.never_false_hit && c.false_hits) fail("never_false_hit (" + std::to_string(c.false_hits) + ")");
  if (v.contract.max_ulp >= 0 && static_cast<double>(c.ulp.max()) > v.contract.max_ulp)
    fail("max_ulp " + std::to_string(v.contract.max_ulp) + " (saw " + std::to_string(c.ulp.max()) + ")");
  if (v.contract.isa_identical && c.isa_mismatches)
    fail("isa_identical (" + std::to_string(c.isa_mismatches) + " rays differ from scalar)");
}

namespace {

using io::describe;

// What kind of failure a note describes: its text up to the first ':'.
std::string failure_kind(const std::string& what) { return what.substr(0, what.find(':')); }

// Keeps, per kind of failure, the kMaxFailures smallest case indices, so a rare kind (a false miss)
// is never crowded out by a common one (false hits near the boundary). Deterministic whatever the
// order the cases were run in.
void keep_failures(std::vector<std::pair<std::uint64_t, std::string>>& v) {
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
    const std::string ka = failure_kind(a.second), kb = failure_kind(b.second);
    return ka != kb ? ka < kb : a < b;
  });
  std::vector<std::pair<std::uint64_t, std::string>> kept;
  std::size_t run = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    run = (i > 0 && failure_kind(v[i].second) == failure_kind(v[i - 1].second)) ? run + 1 : 0;
    if (run < CellResult::kMaxFailures) kept.push_back(v[i]);  // a copy: v[i] is compared next round
  }
  std::sort(kept.begin(), kept.end());
  v = std::move(kept);
}

// False unless a failure of this kind at this index could be among those keep_failures keeps.
bool wants_failure(const CellResult& c, std::string_view kind, std::uint64_t index) {
  std::size_t n = 0;
  std::uint64_t largest = 0;
  for (const auto& [i, what] : c.first_failures)
    if (what.size() > kind.size() && what.compare(0, kind.size(), kind) == 0 && what[kind.size()] == ':') {
      ++n;
      largest = std::max(largest, i);
    }
  return n < CellResult::kMaxFailures || index < largest;
}

void note_failure(CellResult& c, std::uint64_t index, const std::string& what) {
  c.first_failures.emplace_back(index, what);
  if (c.first_failures.size() > 8 * CellResult::kMaxFailures) keep_failures(c.first_failures);
}

bool bits_equal(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Smallest |t| the ulp statistic covers: below it products may underflow and the contract bounds
// are absolute, not relative (box.h).
constexpr float kUlpFloor = 0x1p-100f;
// Embree's FLT_LARGE: larger ray components fail its validity check.
constexpr float kEmbreeLarge = 1.844e18f;
constexpr std::uint64_t kGridEmbreeEvery = 16;

struct Plan {
  PrimitiveType type;
  std::vector<const Variant*> variants;
};

template <class P>
P make_primitive(gen::Dist d, std::uint64_t seed, std::uint64_t block) {
  if constexpr (std::is_same_v<P, Box>) return gen::box_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Obb>) return gen::obb_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Triangle>) return gen::triangle_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Quad>) return gen::quad_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Sphere>) return gen::sphere_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Disk>) return gen::disk_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Plane>) return gen::plane_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Cylinder>) return gen::cylinder_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Ellipsoid>) return gen::ellipsoid_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Cone>) return gen::cone_for(d, seed, block);
  else if constexpr (std::is_same_v<P, Quadric>) return gen::quadric_for(d, seed, block);
  else return gen::grid_for(d, seed, block);
}
template <class P>
Ray make_ray(gen::Dist d, std::uint64_t seed, std::uint64_t index, const P& p) {
  if constexpr (std::is_same_v<P, Box>) return gen::box_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Obb>) return gen::obb_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Triangle>) return gen::triangle_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Quad>) return gen::quad_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Sphere>) return gen::sphere_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Disk>) return gen::disk_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Plane>) return gen::plane_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Cylinder>) return gen::cylinder_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Ellipsoid>) return gen::ellipsoid_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Cone>) return gen::cone_ray(d, seed, index, p);
  else if constexpr (std::is_same_v<P, Quadric>) return gen::quadric_ray(d, seed, index, p);
  else return gen::grid_ray(d, seed, index, p);
}

/// The exact answer for one ray and one solid or surface, in the fields the campaign compares.
struct Exact {
  HitStatus status = kMiss;
  float t = 0.0f;
  glm::vec3 ng{0.0f};
  float u = 0.0f, v = 0.0f;
};
template <class P>
Exact exact_hit(const Ray& r, const P& p) {
  if constexpr (std::is_same_v<P, Triangle> || std::is_same_v<P, Quad>) {
    ref::ExactTriHit h;
    if constexpr (std::is_same_v<P, Triangle>) h = ref::triangle(r, p);
    else h = ref::quad(r, p);
    return Exact{h.status, h.t, h.ng, h.u, h.v};
  } else if constexpr (std::is_same_v<P, Sphere> || std::is_same_v<P, Ellipsoid>) {
    // The reference has no (u, v) for spheres and ellipsoids: the campaign does not compare them
    // (uv_ulp stays empty).
    ref::ExactSphereHit h;
    if constexpr (std::is_same_v<P, Sphere>) h = ref::sphere(r, p);
    else h = ref::ellipsoid(r, p);
    return Exact{h.status, h.t, h.ng, 0.0f, 0.0f};
  } else if constexpr (std::is_same_v<P, Disk> || std::is_same_v<P, Plane>) {
    // Nor for disks and planes (uv_ulp stays empty).
    ref::ExactPlanarHit h;
    if constexpr (std::is_same_v<P, Disk>) h = ref::disk(r, p);
    else h = ref::plane(r, p);
    return Exact{h.status, h.t, h.ng, 0.0f, 0.0f};
  } else if constexpr (std::is_same_v<P, Cylinder> || std::is_same_v<P, Cone>) {
    // Nor for cylinders and cones (uv_ulp stays empty).
    ref::ExactCylinderHit h;
    if constexpr (std::is_same_v<P, Cylinder>) h = ref::cylinder(r, p);
    else h = ref::cone(r, p);
    return Exact{h.status, h.t, h.ng, 0.0f, 0.0f};
  } else if constexpr (std::is_same_v<P, Quadric>) {
    // Nor for general quadrics (uv_ulp stays empty).
    const ref::ExactQuadricHit h = ref::quadric(r, p);
    return Exact{h.status, h.t, h.ng, 0.0f, 0.0f};
  } else {
    ref::ExactHit h;
    if constexpr (std::is_same_v<P, Box>) h = ref::box(r, p);
    else h = ref::obb(r, p);
    return Exact{h.status, h.t, h.ng, h.u, h.v};
  }
}

bool same_result(const TraceResult& a, const TraceResult& b, std::size_t i, const std::vector<std::size_t>& ra,
                 const std::vector<std::size_t>& rb) {
  const HitBuffer &x = a.hits, &y = b.hits;
  if (x.status[i] != y.status[i]) return false;
  auto eqf = [&](const auto& p, const auto& q) { return p.empty() || bits_equal(p[i], q[i]); };
  auto eqi = [&](const auto& p, const auto& q) { return p.empty() || p[i] == q[i]; };
  if (!eqf(x.t, y.t) || !eqf(x.t_exit, y.t_exit) || !eqi(x.id, y.id) || !eqi(x.sub, y.sub) || !eqf(x.u, y.u) ||
      !eqf(x.v, y.v))
    return false;
  for (int k = 0; k < 3; ++k)
    if (!eqf(x.ng[k], y.ng[k])) return false;
  if (ra[i + 1] - ra[i] != rb[i + 1] - rb[i]) return false;
  for (std::size_t k = 0; k < ra[i + 1] - ra[i]; ++k)
    if (std::memcmp(&a.all[ra[i] + k], &b.all[rb[i] + k], sizeof(HitRecord)) != 0) return false;
  return true;
}

// Offsets of each ray's records in an all-hits list (records are sorted by ray).
std::vector<std::size_t> ray_offsets(const TraceResult& r, std::size_t n) {
  std::vector<std::size_t> off(n + 1, 0);
  for (const HitRecord& h : r.all) ++off[h.ray + 1];
  for (std::size_t i = 0; i < n; ++i) off[i + 1] += off[i];
  return off;
}

class Campaign {
 public:
  explicit Campaign(const FuzzOptions& o) : o_(o) {
    if (o_.shards < 1 || o_.shard < 0 || o_.shard >= o_.shards) throw std::invalid_argument("bad shard");
    if (o_.rays == 0) throw std::invalid_argument("rays must be positive");
    variants_ = o_.kernels;
    if (variants_.empty())
      for (const Variant& v : variants()) variants_.push_back(&v);
    dists_ = o_.dists;
    if (dists_.empty()) dists_.assign(gen::kAllDists.begin(), gen::kAllDists.end());
    isas_ = o_.isas;
    if (isas_.empty())
      for (Isa i : kAllIsas)
        if (isa_supported(i)) isas_.push_back(i);
    for (Isa i : isas_)
      if (!isa_supported(i)) throw std::invalid_argument("ISA " + std::string(isa_name(i)) + " is not supported on this CPU");
    for (PrimitiveType t : {PrimitiveType::kBox, PrimitiveType::kObb, PrimitiveType::kGrid, PrimitiveType::kTriangle,
                            PrimitiveType::kQuad, PrimitiveType::kSphere, PrimitiveType::kDisk, PrimitiveType::kPlane,
                            PrimitiveType::kCylinder, PrimitiveType::kEllipsoid, PrimitiveType::kCone,
                            PrimitiveType::kQuadric}) {
      Plan p{t, {}};
      for (const Variant* v : variants_)
        if (v->primitive == t) p.variants.push_back(v);
      if (!p.variants.empty()) plans_.push_back(p);
    }
    // Not "threads=1": with TBB, Embree turns a thread count into a process-wide
    // tbb::global_control, which would run this campaign's own parallel_for on one core. The
    // scenes are one primitive each, so what Embree reports does not depend on its BVH's shape.
    if (o_.embree) device_ = std::make_unique<embree::Device>("threads=0,verbose=0");
  }

  FuzzReport run() {
    FuzzReport rep;
    rep.seed = o_.seed;
    rep.embree_robust = o_.embree_robust;
    rep.rays = o_.rays;
    rep.shard = o_.shard;
    rep.shards = o_.shards;
    const std::uint64_t blocks = (o_.rays + gen::kRaysPerPrimitive - 1) / gen::kRaysPerPrimitive;
    const std::uint64_t b0 = blocks * static_cast<std::uint64_t>(o_.shard) / static_cast<std::uint64_t>(o_.shards);
    const std::uint64_t b1 = blocks * static_cast<std::uint64_t>(o_.shard + 1) / static_cast<std::uint64_t>(o_.shards);
    std::uint64_t total = 0;
    for (const Plan& p : plans_) total += (b1 - b0) * dists_.size() * (p.variants.empty() ? 0 : 1);
    std::atomic<std::uint64_t> done{0};
    std::mutex progress_mutex;
    for (const Plan& plan : plans_) {
      for (gen::Dist d : dists_) {
        const std::size_t ncell = plan.variants.size() * isas_.size();
        tbb::combinable<std::vector<CellResult>> acc([&] { return std::vector<CellResult>(ncell); });
        tbb::parallel_for(tbb::blocked_range<std::uint64_t>(b0, b1, 4), [&](const tbb::blocked_range<std::uint64_t>& r) {
          auto& cells = acc.local();
          for (std::uint64_t b = r.begin(); b != r.end(); ++b) {
            switch (plan.type) {
              case PrimitiveType::kBox: run_block<Box>(plan, d, b, cells); break;
              case PrimitiveType::kObb: run_block<Obb>(plan, d, b, cells); break;
              case PrimitiveType::kGrid: run_block<Grid>(plan, d, b, cells); break;
              case PrimitiveType::kTriangle: run_block<Triangle>(plan, d, b, cells); break;
              case PrimitiveType::kQuad: run_block<Quad>(plan, d, b, cells); break;
              case PrimitiveType::kSphere: run_block<Sphere>(plan, d, b, cells); break;
              case PrimitiveType::kDisk: run_block<Disk>(plan, d, b, cells); break;
              case PrimitiveType::kPlane: run_block<Plane>(plan, d, b, cells); break;
              case PrimitiveType::kCylinder: run_block<Cylinder>(plan, d, b, cells); break;
              case PrimitiveType::kEllipsoid: run_block<Ellipsoid>(plan, d, b, cells); break;
              case PrimitiveType::kCone: run_block<Cone>(plan, d, b, cells); break;
              case PrimitiveType::kQuadric: run_block<Quadric>(plan, d, b, cells); break;
            }
          }
          const std::uint64_t now = done += r.size();
          if (o_.progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);
            o_.progress(now, total);
          }
        });
        std::vector<CellResult> cells(ncell);
        acc.combine_each([&](const std::vector<CellResult>& part) {
          for (std::size_t k = 0; k < ncell; ++k) cells[k].merge(part[k]);
        });
        for (std::size_t vi = 0; vi < plan.variants.size(); ++vi)
          for (std::size_t ii = 0; ii < isas_.size(); ++ii) {
            CellResult& c = cells[vi * isas_.size() + ii];
            c.kernel = std::string(plan.variants[vi]->name);
            c.isa = std::string(isa_name(isas_[ii]));
            c.dist = std::string(gen::dist_name(d));
            c.seed = o_.seed;
            c.isa_compared = isas_[ii] != Isa::kScalar;
            check_contract(*plan.variants[vi], c);
            rep.cells.push_back(std::move(c));
          }
      }
    }
    std::sort(rep.cells.begin(), rep.cells.end(), [](const CellResult& a, const CellResult& b) {
      return std::tie(a.kernel, a.isa, a.dist) < std::tie(b.kernel, b.isa, b.dist);
    });
    return rep;
  }

 private:
  template <class P>
  void run_block(const Plan& plan, gen::Dist d, std::uint64_t block, std::vector<CellResult>& cells) {
    const std::uint64_t first = block * gen::kRaysPerPrimitive;
    const std::uint64_t last = std::min(first + gen::kRaysPerPrimitive, o_.rays);
    const std::size_t n = static_cast<std::size_t>(last - first);
    const P prim = make_primitive<P>(d, o_.seed, block);
    Scene scene;
    scene.add(prim);
    RayBatch rays(n);
    for (std::size_t i = 0; i < n; ++i) rays.set(i, make_ray<P>(d, o_.seed, first + i, prim));
    constexpr bool kGrid = std::is_same_v<P, Grid>;

    // The exact reference, once per case.
    std::vector<Exact> exact(n);
    std::vector<std::vector<ref::ExactCell>> exact_cells(kGrid ? n : 0);
    for (std::size_t i = 0; i < n; ++i) {
      if constexpr (kGrid) {
        exact_cells[i] = ref::grid_cells(rays.get(i), prim);
        const Ray r = rays.get(i);
        exact[i].status = !is_valid(r) ? kInvalid : exact_cells[i].empty() ? kMiss : kHit;
      } else {
        exact[i] = exact_hit<P>(rays.get(i), prim);
      }
    }

    // The Embree oracle with reference callbacks; entry points rotate with the block index.
    // Embree's rays must have |org|, |dir| ≤ 1.844e18 (its RayK::valid); others are not compared.
    bool embree_ok = false;
    TraceResult em;
    std::vector<char> embree_ray_ok(n, 1);
    // A grid becomes one Embree primitive per cell (up to 16^3 per block), whose BVH build costs
    // far more than the block's rays: grids are compared with Embree on one block in kGridEmbreeEvery.
    const bool embree_block = device_ && (!kGrid || block % kGridEmbreeEvery == 0);
    if (embree_block) {
      embree::BuildOptions bo;
      bo.robust = o_.embree_robust;
      embree::EmbreeScene es(*device_, scene, embree::reference_callbacks(), bo);
      if (es.unrepresentable().empty()) {
        RayBatch er = rays;
        for (std::size_t i = 0; i < n; ++i) {
          const Ray r = rays.get(i);
          for (int a = 0; a < 3; ++a)
            if (!(std::fabs(r.org[a]) <= kEmbreeLarge && std::fabs(r.dir[a]) <= kEmbreeLarge) && is_valid(r))
              embree_ray_ok[i] = 0;
          if (!embree_ray_ok[i]) er.set(i, Ray{glm::vec3(std::nanf("")), glm::vec3(0.0f), 0.0f, 0.0f});
        }
        const embree::EntryPoint ep = embree::kAllEntryPoints[block % embree::kAllEntryPoints.size()];
        embree::trace(es, er, TraceRequest{Query::kCount, 0}, ep, em);
        embree_ok = true;
      }
    }

    const TraceRequest req = kGrid ? TraceRequest{Query::kAll, kFieldT | kFieldId | kFieldNormal}
                                   : TraceRequest{Query::kClosest, kAllFields};
    for (std::size_t vi = 0; vi < plan.variants.size(); ++vi) {
      const Variant* v = plan.variants[vi];
      const Variant* chosen[] = {v};
      TraceResult scalar;
      trace_scene(scene, rays, req, Isa::kScalar, chosen, scalar);
      const auto scalar_off = ray_offsets(scalar, n);
      for (std::size_t ii = 0; ii < isas_.size(); ++ii) {
        CellResult& c = cells[vi * isas_.size() + ii];
        TraceResult got;
        if (isas_[ii] == Isa::kScalar) got = scalar;
        else trace_scene(scene, rays, req, isas_[ii], chosen, got);
        const auto off = ray_offsets(got, n);
        for (std::size_t i = 0; i < n; ++i) {
          const Ray ray = rays.get(i);
          const std::uint64_t index = first + i;
          auto fail = [&](const char* what) {
            // Formatting a case costs more than testing it: only for cases that may be kept.
            if (wants_failure(c, what, index))
              note_failure(c, index, std::string(what) + ": " + describe(ray) + " vs " + describe(prim));
          };
          ++c.rays;
          if (isas_[ii] != Isa::kScalar && !same_result(got, scalar, i, off, scalar_off)) {
            ++c.isa_mismatches;
            fail("differs from scalar");
          }
          const int ks = got.hits.status[i];
          const int rs = exact[i].status;
          if (rs == kInvalid) ++c.invalid_rays;
          if ((rs == kInvalid) != (ks == kInvalid)) {
            ++c.status_errors;
            fail("validity differs from the reference");
            continue;
          }
          if (rs == kInvalid) continue;
          if constexpr (kGrid) {
            compare_cells(c, got, off, i, exact_cells[i], ray, fail);
          } else {
            const bool kh = ks == kHit, rh = rs == kHit;
            c.hits += rh;
            if (kh && !rh) {
              ++c.false_hits;
              fail("false hit");
            }
            if (!kh && rh) {
              ++c.false_misses;
              fail("false miss");
            }
            if (kh) {
              const float t = got.hits.t[i], te = got.hits.exit(i);
              if (!(t >= ray.tnear && t <= te && te <= ray.tfar)) {
                ++c.nan_results;
                fail("t not inside [tnear, tfar]");
              }
            }
            if (kh && rh) {
              const float rt = exact[i].t;
              if (rt == 0.0f || std::fabs(rt) >= kUlpFloor) c.ulp.add(ref::ulp_diff(got.hits.t[i], rt));
              const glm::vec3 kn(got.hits.ng[0][i], got.hits.ng[1][i], got.hits.ng[2][i]);
              if (kn != exact[i].ng) ++c.normal_mismatches;
              if constexpr (!std::is_same_v<P, Sphere> && !std::is_same_v<P, Disk> && !std::is_same_v<P, Plane> &&
                            !std::is_same_v<P, Cylinder> && !std::is_same_v<P, Ellipsoid> && !std::is_same_v<P, Cone> &&
                            !std::is_same_v<P, Quadric>)
                c.uv_ulp.add(std::max(std::llabs(ref::ulp_diff(got.hits.u[i], exact[i].u)),
                                      std::llabs(ref::ulp_diff(got.hits.v[i], exact[i].v))));
            }
          }
          if (embree_block) {
            if (!embree_ok || !embree_ray_ok[i]) {
              ++c.embree_unrepresentable;
            } else {
              ++c.embree_compared;
              const bool kh = ks == kHit, eh = em.hits.status[i] == kHit, rh = rs == kHit;
              if (kh != eh) {
                ++c.embree_mismatches;
                if (rh == kh) {
                  ++c.embree_ref_sided_kernel;
                  fail(eh ? "Embree hit where the reference misses" : "Embree missed a reference hit");
                } else {
                  ++c.embree_ref_sided_embree;
                }
              }
            }
          }
        }
      }
    }
  }

  template <class Fail>
  void compare_cells(CellResult& c, const TraceResult& got, const std::vector<std::size_t>& off, std::size_t i,
                     const std::vector<ref::ExactCell>& ex, const Ray& ray, Fail&& fail) {
    c.hits += ex.size();
    std::vector<const HitRecord*> mine;
    for (std::size_t k = off[i]; k < off[i + 1]; ++k) mine.push_back(&got.all[k]);
    bool bad = false;
    for (const HitRecord* h : mine) {
      if (!(h->t >= ray.tnear && h->t <= h->t_exit && h->t_exit <= ray.tfar)) {
        ++c.nan_results;
        fail("cell t not inside [tnear, tfar]");
      }
      const auto it = std::find_if(ex.begin(), ex.end(), [&](const ref::ExactCell& e) { return e.cell == h->sub; });
      if (it == ex.end()) {
        ++c.false_hits;
        bad = true;
      } else if (it->t_enter == 0.0f || std::fabs(it->t_enter) >= kUlpFloor) {
        c.ulp.add(ref::ulp_diff(h->t, it->t_enter));
      }
    }
    for (const ref::ExactCell& e : ex)
      if (std::none_of(mine.begin(), mine.end(), [&](const HitRecord* h) { return h->sub == e.cell; })) {
        ++c.false_misses;
        bad = true;
      }
    if (bad) fail("cell list differs from the exact walk");
  }

  FuzzOptions o_;
  std::vector<const Variant*> variants_;
  std::vector<gen::Dist> dists_;
  std::vector<Isa> isas_;
  std::vector<Plan> plans_;
  std::unique_ptr<embree::Device> device_;
};

}  // namespace

FuzzReport run_fuzz(const FuzzOptions& options) {
  std::unique_ptr<tbb::global_control> limit;
  if (options.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(options.threads));
  Campaign c(options);
  return c.run();
}

// ---------------------------------------------------------------- JSON

nlohmann::json to_json(const FuzzReport& r) {
  nlohmann::json cells = nlohmann::json::array();
  for (const CellResult& c : r.cells) {
    nlohmann::json fails = nlohmann::json::array();
    for (const auto& [idx, what] : c.first_failures) fails.push_back({{"case", idx}, {"what", what}});
    cells.push_back({
        {"kernel", c.kernel},
        {"isa", c.isa},
        {"dist", c.dist},
        {"rays", c.rays},
        {"seed", c.seed},
        {"invalid_rays", c.invalid_rays},
        {"reference_hits", c.hits},
        {"false_hits", c.false_hits},
        {"false_misses", c.false_misses},
        {"status_errors", c.status_errors},
        {"bad_t", c.nan_results},
        {"normal_mismatches", c.normal_mismatches},
        {"ulp_p50", c.ulp.quantile(0.5)},
        {"ulp_p99", c.ulp.quantile(0.99)},
        {"ulp_max", c.ulp.max()},
        {"ulp_samples", c.ulp.count()},
        {"ulp_histogram", c.ulp.to_json()},
        {"uv_ulp_p50", c.uv_ulp.quantile(0.5)},
        {"uv_ulp_p99", c.uv_ulp.quantile(0.99)},
        {"uv_ulp_max", c.uv_ulp.max()},
        {"uv_ulp_histogram", c.uv_ulp.to_json()},
        {"isa_identical", c.isa_mismatches == 0},
        {"isa_mismatches", c.isa_mismatches},
        {"isa_compared", c.isa_compared},
        {"embree_compared", c.embree_compared},
        {"embree_mismatches", c.embree_mismatches},
        {"embree_sided", {{"reference_with_kernel", c.embree_ref_sided_kernel}, {"reference_with_embree", c.embree_ref_sided_embree}}},
        {"embree_unrepresentable", c.embree_unrepresentable},
        {"contract", c.contract_held() ? "held" : "broken"},
        {"broken", c.broken},
        {"first_failures", fails},
    });
  }
  return {{"format", "isect-fuzz-1"}, {"seed", r.seed}, {"rays", r.rays}, {"shard", r.shard},
          {"embree_scene", r.embree_robust ? "robust" : "default"},
          {"shards", r.shards}, {"all_held", r.all_held()}, {"cells", cells}};
}

FuzzReport report_from_json(const nlohmann::json& j) {
  auto field = [](const nlohmann::json& o, const char* k) -> const nlohmann::json& {
    if (!o.is_object() || !o.contains(k)) throw std::runtime_error(std::string("missing field '") + k + "'");
    return o.at(k);
  };
  if (field(j, "format") != "isect-fuzz-1") throw std::runtime_error("format: not an isect fuzz report");
  FuzzReport r;
  r.seed = field(j, "seed").get<std::uint64_t>();
  if (j.contains("embree_scene")) {
    const std::string es = j["embree_scene"].get<std::string>();
    if (es != "robust" && es != "default") throw std::runtime_error("embree_scene: expected \"robust\" or \"default\"");
    r.embree_robust = es == "robust";
  }
  r.rays = field(j, "rays").get<std::uint64_t>();
  r.shard = field(j, "shard").get<int>();
  r.shards = field(j, "shards").get<int>();
  std::size_t k = 0;
  for (const auto& c : field(j, "cells")) {
    try {
      CellResult x;
      x.kernel = field(c, "kernel").get<std::string>();
      x.isa = field(c, "isa").get<std::string>();
      x.dist = field(c, "dist").get<std::string>();
      x.rays = field(c, "rays").get<std::uint64_t>();
      x.seed = field(c, "seed").get<std::uint64_t>();
      x.invalid_rays = field(c, "invalid_rays").get<std::uint64_t>();
      x.hits = field(c, "reference_hits").get<std::uint64_t>();
      x.false_hits = field(c, "false_hits").get<std::uint64_t>();
      x.false_misses = field(c, "false_misses").get<std::uint64_t>();
      x.status_errors = field(c, "status_errors").get<std::uint64_t>();
      x.nan_results = field(c, "bad_t").get<std::uint64_t>();
      x.normal_mismatches = field(c, "normal_mismatches").get<std::uint64_t>();
      x.ulp = UlpHistogram::from_json(field(c, "ulp_histogram"));
      x.uv_ulp = UlpHistogram::from_json(field(c, "uv_ulp_histogram"));
      x.isa_mismatches = field(c, "isa_mismatches").get<std::uint64_t>();
      x.isa_compared = field(c, "isa_compared").get<bool>();
      x.embree_compared = field(c, "embree_compared").get<std::uint64_t>();
      x.embree_mismatches = field(c, "embree_mismatches").get<std::uint64_t>();
      x.embree_ref_sided_kernel = field(field(c, "embree_sided"), "reference_with_kernel").get<std::uint64_t>();
      x.embree_ref_sided_embree = field(field(c, "embree_sided"), "reference_with_embree").get<std::uint64_t>();
      x.embree_unrepresentable = field(c, "embree_unrepresentable").get<std::uint64_t>();
      x.broken = field(c, "broken").get<std::vector<std::string>>();
      for (const auto& f : field(c, "first_failures"))
        x.first_failures.emplace_back(field(f, "case").get<std::uint64_t>(), field(f, "what").get<std::string>());
      r.cells.push_back(std::move(x));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error("cells[" + std::to_string(k) + "]: " + e.what());
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("cells[" + std::to_string(k) + "]: " + e.what());
    }
    ++k;
  }
  return r;
}

FuzzReport merge(const std::vector<FuzzReport>& parts) {
  if (parts.empty()) throw std::invalid_argument("nothing to merge");
  const FuzzReport& p0 = parts[0];
  std::vector<int> seen(static_cast<std::size_t>(std::max(p0.shards, 1)), 0);
  for (const FuzzReport& p : parts) {
    if (p.seed != p0.seed || p.rays != p0.rays || p.shards != p0.shards || p.embree_robust != p0.embree_robust)
      throw std::invalid_argument(
          "reports come from different campaigns (seed, rays, shard count or Embree scene flags differ)");
    if (p.shard < 0 || p.shard >= p.shards) throw std::invalid_argument("bad shard index in a report");
    if (seen[static_cast<std::size_t>(p.shard)]++)
      throw std::invalid_argument("shard " + std::to_string(p.shard) + "/" + std::to_string(p.shards) + " given twice");
  }
  for (std::size_t s = 0; s < seen.size(); ++s)
    if (!seen[s]) throw std::invalid_argument("shard " + std::to_string(s) + "/" + std::to_string(p0.shards) + " is missing");
  FuzzReport out;
  out.seed = p0.seed;
  out.rays = p0.rays;
  out.embree_robust = p0.embree_robust;
  out.shard = 0;
  out.shards = 1;
  std::map<std::tuple<std::string, std::string, std::string>, CellResult> cells;
  for (const FuzzReport& p : parts)
    for (const CellResult& c : p.cells) {
      auto key = std::make_tuple(c.kernel, c.isa, c.dist);
      auto it = cells.find(key);
      if (it == cells.end()) {
        CellResult base = c;
        cells.emplace(key, base);
      } else {
        it->second.merge(c);
      }
    }
  for (auto& [key, c] : cells) {
    const Variant* v = find_variant(c.kernel);
    if (!v) throw std::invalid_argument("unknown kernel '" + c.kernel + "' in a report");
    check_contract(*v, c);
    out.cells.push_back(c);
  }
  return out;
}

std::string summary_table(const FuzzReport& r) {
  std::ostringstream s;
  char line[512];
  std::snprintf(line, sizeof line, "%-16s %-7s %-10s %9s %8s %8s %7s %7s %9s %5s %8s  %s\n", "kernel", "isa", "dist",
                "rays", "f.hit", "f.miss", "ulp50", "ulp99", "ulpmax", "isa=", "embree≠", "contract");
  s << line;
  for (const CellResult& c : r.cells) {
    std::snprintf(line, sizeof line, "%-16s %-7s %-10s %9llu %8llu %8llu %7lld %7lld %9lld %5s %8llu  %s\n",
                  c.kernel.c_str(), c.isa.c_str(), c.dist.c_str(), static_cast<unsigned long long>(c.rays),
                  static_cast<unsigned long long>(c.false_hits), static_cast<unsigned long long>(c.false_misses),
                  static_cast<long long>(c.ulp.quantile(0.5)), static_cast<long long>(c.ulp.quantile(0.99)),
                  static_cast<long long>(c.ulp.max()), c.isa_compared ? (c.isa_mismatches ? "no" : "yes") : "-",
                  static_cast<unsigned long long>(c.embree_mismatches), c.contract_held() ? "held" : "BROKEN");
    s << line;
    for (const std::string& b : c.broken) s << "    broken: " << b << "\n";
  }
  return s.str();
}

}  // namespace isect::campaign
