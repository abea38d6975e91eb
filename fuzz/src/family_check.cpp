// The checks of family_check.h: every variant of a family × every supported ISA × every query mode
// against the exact reference (reference.h) and against each other.
#include "family_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <span>

#include "isect/dispatch.h"
#include "isect/embree/oracle.h"
#include "isect/io/describe.h"
#include "isect/reference.h"

namespace isect::fuzz {

namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// Smallest |t| the ulp bound covers, as in the campaign: below it products may underflow and the
// variants' bounds are absolute, not relative.
constexpr float kUlpFloor = 0x1p-100f;

PrimitiveType type_of(const AnyPrimitive& p) { return static_cast<PrimitiveType>(p.index()); }

AnyPrimitive read_primitive(Family family, ByteReader& in) {
  const std::uint8_t kind = in.byte();
  const bool lattice = (kind & 0x80) != 0;
  if (family == Family::kQuadric) {
    const int type = (kind & 0x7f) % 7;
    if (type == 5) {
      Cone c;
      c.p0 = in.vec3(lattice);
      c.r0 = in.real(lattice);
      c.p1 = in.vec3(lattice);
      c.r1 = in.real(lattice);
      c.caps = (in.byte() & 1) != 0;
      return c;
    }
    if (type == 6) {
      Quadric q;
      for (std::size_t i = 0; i < 10; ++i) q.coef[i] = in.real(lattice);
      q.lo = in.vec3(lattice);
      q.hi = in.vec3(lattice);
      return q;
    }
    if (type == 3) {
      Cylinder c;
      c.p0 = in.vec3(lattice);
      c.p1 = in.vec3(lattice);
      c.radius = in.real(lattice);
      c.caps = (in.byte() & 1) != 0;
      return c;
    }
    if (type == 4) {
      Ellipsoid e;
      e.center = in.vec3(lattice);
      e.radii = in.vec3(lattice);
      for (int i = 0; i < 3; ++i) e.axes[i] = in.vec3(lattice);
      return e;
    }
    if (type == 1) {
      Disk d;
      d.center = in.vec3(lattice);
      d.normal = in.vec3(lattice);
      d.radius = in.real(lattice);
      return d;
    }
    if (type == 2) {
      Plane p;
      p.normal = in.vec3(lattice);
      p.offset = in.real(lattice);
      return p;
    }
    Sphere sp;
    sp.center = in.vec3(lattice);
    sp.radius = in.real(lattice);
    return sp;
  }
  const int type = family == Family::kBox ? (kind & 0x7f) % 3 : (kind & 0x7f) % 2;
  if (family == Family::kBox) {
    if (type == 0) {
      Box b;
      b.lo = in.vec3(lattice);
      b.hi = in.vec3(lattice);
      return b;
    }
    if (type == 1) {
      Obb b;
      b.center = in.vec3(lattice);
      b.half = in.vec3(lattice);
      for (int i = 0; i < 3; ++i) b.axes[i] = in.vec3(lattice);
      return b;
    }
    Grid g;
    g.lo = in.vec3(lattice);
    g.hi = in.vec3(lattice);
    for (int a = 0; a < 3; ++a) g.cells[a] = 1 + in.byte() % kMaxGridCells;
    return g;
  }
  if (type == 0) {
    Triangle t;
    t.v0 = in.vec3(lattice);
    t.v1 = in.vec3(lattice);
    t.v2 = in.vec3(lattice);
    return t;
  }
  Quad q;
  q.v0 = in.vec3(lattice);
  q.v1 = in.vec3(lattice);
  q.v2 = in.vec3(lattice);
  q.v3 = in.vec3(lattice);
  return q;
}

/// The exact answer for one primitive, in the terms the checks need.
struct RefAnswer {
  HitStatus status = kMiss;
  float t = 0.0f;                    ///< exact entry t, rounded once
  std::vector<ref::ExactCell> cells; ///< grids: the exact walk
};

RefAnswer reference(const Ray& r, const AnyPrimitive& p) {
  return std::visit(Overloaded{
                        [&](const Box& b) {
                          const ref::ExactHit h = ref::box(r, b);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Obb& b) {
                          const ref::ExactHit h = ref::obb(r, b);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Grid& g) {
                          // The walk has no status of its own: validity is the ray's (as in the campaign).
                          RefAnswer a;
                          if (!is_valid(r)) {
                            a.status = kInvalid;
                            return a;
                          }
                          a.cells = ref::grid_cells(r, g);
                          a.status = a.cells.empty() ? kMiss : kHit;
                          if (!a.cells.empty()) a.t = a.cells.front().t_enter;
                          return a;
                        },
                        [&](const Triangle& t) {
                          const ref::ExactTriHit h = ref::triangle(r, t);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Quad& q) {
                          const ref::ExactTriHit h = ref::quad(r, q);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Sphere& sp) {
                          const ref::ExactSphereHit h = ref::sphere(r, sp);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Disk& d) {
                          const ref::ExactPlanarHit h = ref::disk(r, d);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Plane& pl) {
                          const ref::ExactPlanarHit h = ref::plane(r, pl);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Cylinder& cy) {
                          const ref::ExactCylinderHit h = ref::cylinder(r, cy);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Ellipsoid& e) {
                          const ref::ExactSphereHit h = ref::ellipsoid(r, e);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Cone& co) {
                          const ref::ExactConeHit h = ref::cone(r, co);
                          return RefAnswer{h.status, h.t, {}};
                        },
                        [&](const Quadric& q) {
                          const ref::ExactQuadricHit h = ref::quadric(r, q);
                          return RefAnswer{h.status, h.t, {}};
                        },
                    },
                    p);
}

std::string_view suffix(std::string_view name) { return name.substr(name.find('.') + 1); }

// The variant sets to run: each variant of the family, with its namesakes (same algorithm) for the
// other primitive types present, or their defaults.
std::vector<std::vector<const Variant*>> configurations(Family family, const bool present[kTypeCount]) {
  const std::string_view fam = family == Family::kBox ? "box" : family == Family::kTriangle ? "triangle" : "quadric";
  std::vector<std::vector<const Variant*>> out;
  for (const Variant& v : variants()) {
    if (v.family != fam || !present[static_cast<int>(v.primitive)]) continue;
    std::vector<const Variant*> cfg = {&v};
    for (int t = 0; t < kTypeCount; ++t) {
      const auto type = static_cast<PrimitiveType>(t);
      if (!present[t] || type == v.primitive) continue;
      const Variant* partner = &default_variant(type);
      for (const Variant& w : variants())
        if (w.primitive == type && w.family == fam && suffix(w.name) == suffix(v.name)) partner = &w;
      cfg.push_back(partner);
    }
    std::sort(cfg.begin(), cfg.end(), [](const Variant* a, const Variant* b) { return a->primitive < b->primitive; });
    if (std::find(out.begin(), out.end(), cfg) == out.end()) out.push_back(cfg);
  }
  return out;
}

bool bits_equal(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_hits(const HitBuffer& a, const HitBuffer& b) {
  if (a.status[0] != b.status[0]) return false;
  auto eqf = [](const auto& p, const auto& q) { return p.size() == q.size() && (p.empty() || bits_equal(p[0], q[0])); };
  auto eqi = [](const auto& p, const auto& q) { return p.size() == q.size() && (p.empty() || p[0] == q[0]); };
  bool same = eqf(a.t, b.t) && eqf(a.t_exit, b.t_exit) && eqi(a.id, b.id) && eqi(a.sub, b.sub) && eqf(a.u, b.u) &&
              eqf(a.v, b.v) && eqi(a.count, b.count);
  for (int k = 0; k < 3; ++k) same = same && eqf(a.ng[k], b.ng[k]);
  return same;
}

bool same_records(const std::vector<HitRecord>& a, const std::vector<HitRecord>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(HitRecord)) == 0);
}

std::string hex(float f) {
  char s[32];
  std::snprintf(s, sizeof s, "%a", static_cast<double>(f));
  return s;
}

struct Request {
  TraceRequest req;
  const char* name;
};

class Checker {
 public:
  Checker(Family family, const FamilyCase& c, const char* target) : family_(family), c_(c), target_(target) {
    for (const AnyPrimitive& p : c.prims) {
      std::visit([&](const auto& x) { scene_.add(x); }, p);
      present_[static_cast<int>(type_of(p))] = true;
      ref_.push_back(reference(c.ray, p));
    }
    ref_invalid_ = ref_.front().status == kInvalid;
    for (const RefAnswer& a : ref_)
      if ((a.status == kInvalid) != ref_invalid_) fail_plain("the exact reference classifies the ray differently per primitive");
    rays_.resize(1);
    rays_.set(0, c.ray);
    requests_ = {{{Query::kClosest, kAllFields}, "closest"},
                 {{Query::kAny, 0}, "any"},
                 {{Query::kCount, 0}, "count"},
                 {{Query::kAll, kAllFields}, "all"},
                 {{Query::kClosest, c.extra_fields & kAllFields}, "closest(extra fields)"}};
  }

  void run() {
    for (const auto& cfg : configurations(family_, present_)) {
      cfg_ = &cfg;
      std::vector<std::vector<TraceResult>> by_isa;
      for (Isa isa : kAllIsas) {
        if (!isa_supported(isa)) continue;
        isa_ = isa;
        std::vector<TraceResult> res(requests_.size());
        for (std::size_t q = 0; q < requests_.size(); ++q) {
          query_ = requests_[q].name;
          trace_scene(scene_, rays_, requests_[q].req, isa, std::span<const Variant* const>(cfg), res[q]);
        }
        check_isa(res);
        if (isa != Isa::kScalar && identical_promised()) {
          const std::vector<TraceResult>& s = by_isa.front();
          for (std::size_t q = 0; q < requests_.size(); ++q) {
            query_ = requests_[q].name;
            if (!same_hits(res[q].hits, s[q].hits) || !same_records(res[q].all, s[q].all))
              fail("results differ from the scalar width (contract.isa_identical)");
          }
        }
        by_isa.push_back(std::move(res));
      }
    }
    check_embree();
  }

 private:
  // Embree where its semantics are the library's (embree/oracle.h, docs/embree.md): for scenes of
  // user geometry only, an entry point (4, 8, 16 or 1M, from the input) gives the same bits as
  // rtcIntersect1 in the all and any queries; with the exact reference
  // as the callback of boxes and OBBs (user geometry, padded bounds, tnear < 0 split at 0), Embree
  // finds exactly the boxes and OBBs the exact segment touches, each with the reference's t. Grid
  // cells are closed boxes to the oracle but half-open pieces to the DDA, and native triangles and
  // quads are Embree's own floating-point tests, so for those only the first check and the
  // t-range and id checks apply. Rays or primitives Embree cannot represent are skipped; a
  // primitive Embree misses counts only where the bounds padding covers its node tests' rounding
  // and, for a direction component it clamps (embree::kEmbreeMinDirection, zero included), the
  // drift of its line (embree::node_tests_keep).
  void check_embree() {
    const Ray& r = c_.ray;
    for (int a = 0; a < 3; ++a)
      if (!(std::fabs(r.org[a]) <= embree::kEmbreeMaxCoordinate && std::fabs(r.dir[a]) <= embree::kEmbreeMaxCoordinate))
        if (!ref_invalid_) return;
    // The index of each primitive in its type's array of the scene (what the oracle's functions take).
    std::vector<std::size_t> index_in_type(c_.prims.size());
    {
      std::map<PrimitiveType, std::size_t> seen;
      for (std::size_t i = 0; i < c_.prims.size(); ++i) index_in_type[i] = seen[type_of(c_.prims[i])]++;
    }
    static embree::Device device("threads=1,verbose=0");
    const embree::EmbreeScene es(device, scene_, embree::reference_callbacks());
    const bool complete = es.unrepresentable().empty();
    // Embree's own triangle and quad tests are separate code per packet width, which Embree does not
    // promise to round alike; the oracle's callbacks (user geometry) compute the same values at every
    // width, so there the entry points must agree bit for bit.
    bool native = false;
    for (const AnyPrimitive& p : c_.prims) native = native || es.is_native(type_of(p));
    cfg_ = nullptr;
    isa_ = Isa::kScalar;
    std::vector<HitRecord> first_all;
    int first_any = 0;
    // rtcIntersect1 and one other entry point, picked from the input's bits so that the fuzzer
    // reaches every one (five per input would make the target several times slower).
    std::uint32_t pick = 0;
    for (float f : {r.org.x, r.org.y, r.org.z, r.dir.x, r.dir.y, r.dir.z, r.tnear, r.tfar}) {
      std::uint32_t u;
      std::memcpy(&u, &f, sizeof u);
      pick = pick * 31u + u;
    }
    const embree::EntryPoint other = embree::kAllEntryPoints[1 + pick % (embree::kAllEntryPoints.size() - 1)];
    for (embree::EntryPoint ep : {embree::EntryPoint::k1, other}) {
      const std::string where = "Embree rtcIntersect" + std::string(embree::entry_point_name(ep));
      TraceResult all, any;
      embree::trace(es, rays_, TraceRequest{Query::kAll, kAllFields}, ep, all);
      embree::trace(es, rays_, TraceRequest{Query::kAny, 0}, ep, any);
      if (ref_invalid_) {
        if (all.hits.status[0] != kInvalid || any.hits.status[0] != kInvalid || !all.all.empty())
          fail_plain(where + ": an invalid ray is not reported kInvalid");
        continue;
      }
      if (ep == embree::EntryPoint::k1) {
        first_all = all.all;
        first_any = any.hits.status[0];
      } else if (!native && (!same_records(all.all, first_all) || any.hits.status[0] != first_any)) {
        fail_plain(where + ": differs from rtcIntersect1 (all or any query)");
      }
      if ((any.hits.status[0] == kHit) != !all.all.empty()) fail_plain(where + ": any and all disagree on hit or miss");
      for (const HitRecord& h : all.all) {
        if (h.id < 0 || static_cast<std::size_t>(h.id) >= c_.prims.size()) fail_plain(where + ": a record names an id not in the scene");
        if (!(std::isfinite(h.t) && h.t >= r.tnear && h.t <= r.tfar))
          fail_plain(where + ": record t = " + hex(h.t) + " outside [tnear, tfar]");
      }
      if (!complete) continue;
      for (std::size_t i = 0; i < c_.prims.size(); ++i) {
        const PrimitiveType type = type_of(c_.prims[i]);
        if (type != PrimitiveType::kBox && type != PrimitiveType::kObb && type != PrimitiveType::kPlane &&
            type != PrimitiveType::kCylinder && type != PrimitiveType::kEllipsoid && type != PrimitiveType::kCone &&
            type != PrimitiveType::kQuadric)
          continue;
        const auto id = static_cast<std::int32_t>(i);
        const auto rec = std::find_if(all.all.begin(), all.all.end(), [&](const HitRecord& h) { return h.id == id; });
        const bool exact_hit = ref_[i].status == kHit;
        if (type == PrimitiveType::kPlane && exact_hit && !within_plane_extent(r, ref_[i].t)) continue;
        if (exact_hit && rec == all.all.end() && !embree::node_tests_keep(scene_, type, index_in_type[i], r, ref_[i].t))
          continue;
        if (exact_hit != (rec != all.all.end()))
          fail_plain(where + (exact_hit ? ": misses #" : ": hits #") + std::to_string(i) +
                     (exact_hit ? " that the exact segment touches (t " + hex(ref_[i].t) + ")" : " that the exact segment misses") +
                     " with the reference as its callback");
        if (exact_hit && !bits_equal(rec->t, ref_[i].t))
          fail_plain(where + ": t = " + hex(rec->t) + " on #" + std::to_string(i) + ", the reference callback gives " + hex(ref_[i].t));
      }
    }
  }

  // A plane's Embree primitive is bounded by the cube |x| ≤ kPlaneExtent: hits comfortably inside it.
  static bool within_plane_extent(const Ray& r, float t) {
    for (int a = 0; a < 3; ++a)
      if (!(std::fabs(static_cast<double>(r.org[a]) + static_cast<double>(t) * r.dir[a]) <= 0.5 * embree::kPlaneExtent))
        return false;
    return true;
  }

  bool identical_promised() const {
    return std::all_of(cfg_->begin(), cfg_->end(), [](const Variant* v) { return v->contract.isa_identical; });
  }
  const Variant& variant_for(std::int32_t id) const {
    const PrimitiveType t = type_of(c_.prims[static_cast<std::size_t>(id)]);
    for (const Variant* v : *cfg_)
      if (v->primitive == t) return *v;
    std::abort();  // configurations() gives every present type a variant
  }

  [[noreturn]] void fail_plain(const std::string& what) const {
    std::fprintf(stderr, "%s: %s: %s\n", target_, what.c_str(), describe_case(c_).c_str());
    std::fflush(stderr);
    std::abort();
  }
  [[noreturn]] void fail(const std::string& what) const {
    std::string kernels;
    for (const Variant* v : *cfg_) kernels += (kernels.empty() ? "" : ",") + std::string(v->name);
    fail_plain(what + " [kernels=" + kernels + " isa=" + std::string(isa_name(isa_)) + " query=" + query_ + "]");
  }

  void check_t(float t, float t_exit, const char* what) const {
    const Ray& r = c_.ray;
    if (!(std::isfinite(t) && std::isfinite(t_exit) && t >= r.tnear && t <= t_exit && t_exit <= r.tfar))
      fail(std::string(what) + ": t = " + hex(t) + ", t_exit = " + hex(t_exit) + " not within tnear <= t <= t_exit <= tfar");
  }

  // never_false_hit and max_ulp for one reported hit of primitive `id` (grids: cell `sub`).
  void check_against_reference(std::int32_t id, std::int32_t sub, float t, const char* what) const {
    if (id < 0 || static_cast<std::size_t>(id) >= c_.prims.size()) fail(std::string(what) + ": id " + std::to_string(id) + " is not in the scene");
    const RefAnswer& a = ref_[static_cast<std::size_t>(id)];
    const Contract& k = variant_for(id).contract;
    const bool grid = type_of(c_.prims[static_cast<std::size_t>(id)]) == PrimitiveType::kGrid;
    bool exact_hit = a.status == kHit;
    float exact_t = a.t;
    if (grid) {
      const Grid& g = std::get<Grid>(c_.prims[static_cast<std::size_t>(id)]);
      if (sub < 0 || sub >= g.cells.x * g.cells.y * g.cells.z)
        fail(std::string(what) + ": cell " + std::to_string(sub) + " is not in the grid");
      const auto it = std::find_if(a.cells.begin(), a.cells.end(), [&](const ref::ExactCell& e) { return e.cell == sub; });
      exact_hit = it != a.cells.end();
      if (exact_hit) exact_t = it->t_enter;
    } else if (type_of(c_.prims[static_cast<std::size_t>(id)]) == PrimitiveType::kSphere ||
               type_of(c_.prims[static_cast<std::size_t>(id)]) == PrimitiveType::kEllipsoid ||
               type_of(c_.prims[static_cast<std::size_t>(id)]) == PrimitiveType::kQuadric) {
      if (sub != 0 && sub != 1)
        fail(std::string(what) + ": sub-index " + std::to_string(sub) + " is not a sphere, ellipsoid or quadric root (0 or 1)");
    } else if (type_of(c_.prims[static_cast<std::size_t>(id)]) == PrimitiveType::kDisk ||
               type_of(c_.prims[static_cast<std::size_t>(id)]) == PrimitiveType::kPlane) {
      if (sub != 0) fail(std::string(what) + ": sub-index " + std::to_string(sub) + " for a disk or plane (one root, 0)");
    } else if (type_of(c_.prims[static_cast<std::size_t>(id)]) == PrimitiveType::kCylinder ||
               type_of(c_.prims[static_cast<std::size_t>(id)]) == PrimitiveType::kCone) {
      if (sub < 0 || sub > 3)
        fail(std::string(what) + ": sub-index " + std::to_string(sub) + " is not a cylinder or cone piece (0 … 3)");
    } else if (sub != -1) {
      fail(std::string(what) + ": sub-index " + std::to_string(sub) + " for a standalone primitive");
    }
    if (k.never_false_hit && !exact_hit)
      fail(std::string(what) + ": hit on #" + std::to_string(id) + " that the exact segment misses (never_false_hit)");
    if (k.max_ulp >= 0 && exact_hit && (exact_t == 0.0f || std::fabs(exact_t) >= kUlpFloor)) {
      const std::int64_t d = std::llabs(ref::ulp_diff(t, exact_t));
      if (static_cast<double>(d) > k.max_ulp)
        fail(std::string(what) + ": t = " + hex(t) + " is " + std::to_string(d) + " ulps from the exact " + hex(exact_t) +
             " on #" + std::to_string(id) + " (max_ulp " + std::to_string(k.max_ulp) + ")");
    }
  }

  // What a closest query with every field holds for a miss or an invalid ray (hit.h).
  static bool miss_values(const HitBuffer& h) {
    bool clean = h.t[0] == 0.0f && h.exit(0) == 0.0f && h.id[0] == -1 && h.sub[0] == -1 && h.u[0] == 0.0f && h.v[0] == 0.0f;
    for (int a = 0; a < 3; ++a) clean = clean && h.ng[a][0] == 0.0f;
    return clean;
  }

  void check_isa(const std::vector<TraceResult>& res) {
    const HitBuffer& closest = res[0].hits;
    const HitBuffer& any = res[1].hits;
    const HitBuffer& count = res[2].hits;
    const std::vector<HitRecord>& all = res[3].all;
    for (std::size_t q = 0; q < requests_.size(); ++q) {
      query_ = requests_[q].name;
      const std::int32_t st = res[q].hits.status[0];
      if (ref_invalid_ && st != kInvalid) fail("an invalid ray is not reported kInvalid");
      if (!ref_invalid_ && st != kHit && st != kMiss) fail("a valid ray is reported with status " + std::to_string(st));
    }
    query_ = "all";
    for (const HitRecord& h : all)
      if (h.ray != 0) fail("an all-hits record names ray " + std::to_string(h.ray) + " of a batch of one");
    if (ref_invalid_) {
      query_ = "closest";
      if (!miss_values(closest)) fail("an invalid ray with fields other than the miss values (t = 0, id = sub = -1, ng = uv = 0)");
      query_ = "all";
      if (!all.empty()) fail("all-hits records for an invalid ray");
      query_ = "count";
      if (count.count[0] != 0) fail("a nonzero count for an invalid ray");
      return;
    }

    // The modes agree with each other.
    const bool hit = closest.status[0] == kHit;
    query_ = "any";
    if ((any.status[0] == kHit) != hit) fail("any and closest disagree on hit or miss");
    query_ = "count";
    if ((count.status[0] == kHit) != hit || (count.count[0] > 0) != hit)
      fail("count " + std::to_string(count.count[0]) + " and closest disagree on hit or miss");
    if (static_cast<std::size_t>(count.count[0]) != all.size())
      fail("count " + std::to_string(count.count[0]) + " is not the number of all-hits records (" + std::to_string(all.size()) + ")");
    query_ = "all";
    if ((res[3].hits.status[0] == kHit) != hit || all.empty() == hit) fail("all and closest disagree on hit or miss");
    for (std::size_t k = 1; k < all.size(); ++k) {
      const HitRecord &a = all[k - 1], &b = all[k];
      if (!(a.t < b.t || (a.t == b.t && (a.id < b.id || (a.id == b.id && a.sub < b.sub)))))
        fail("all-hits records are not sorted by (t, id, sub) without repeats");
    }
    for (const HitRecord& h : all) {
      check_t(h.t, h.t_exit, "all-hits record");
      check_against_reference(h.id, h.sub, h.t, "all-hits record");
    }
    query_ = "closest";
    if (hit) {
      check_t(closest.t[0], closest.exit(0), "closest hit");
      check_against_reference(closest.id[0], closest.sub[0], closest.t[0], "closest hit");
      const HitRecord& first = all.front();
      std::string differ;
      auto field = [&](const char* name, float a, float b) {
        if (!bits_equal(a, b)) differ += std::string(" ") + name + " " + hex(a) + " vs " + hex(b);
      };
      field("t", closest.t[0], first.t);
      field("t_exit", closest.exit(0), first.t_exit);
      if (closest.id[0] != first.id || closest.sub[0] != first.sub)
        differ += " id/sub " + std::to_string(closest.id[0]) + "/" + std::to_string(closest.sub[0]) + " vs " +
                  std::to_string(first.id) + "/" + std::to_string(first.sub);
      for (int a = 0; a < 3; ++a) field(a == 0 ? "ng.x" : a == 1 ? "ng.y" : "ng.z", closest.ng[a][0], first.ng[a]);
      field("u", closest.u[0], first.u);
      field("v", closest.v[0], first.v);
      if (!differ.empty()) fail("the closest hit is not the first all-hits record (closest vs all):" + differ);
    } else if (!miss_values(closest)) {
      fail("a miss with fields other than the miss values (t = 0, id = sub = -1, ng = uv = 0)");
    }

    // never_false_miss: every primitive the exact segment touches is reported.
    for (std::size_t i = 0; i < c_.prims.size(); ++i) {
      if (ref_[i].status != kHit || !variant_for(static_cast<std::int32_t>(i)).contract.never_false_miss) continue;
      const auto id = static_cast<std::int32_t>(i);
      query_ = "all";
      if (std::none_of(all.begin(), all.end(), [&](const HitRecord& h) { return h.id == id; }))
        fail("#" + std::to_string(i) + " touched by the exact segment (t " + hex(ref_[i].t) + ") is missing (never_false_miss)");
    }

    // A closest query with fewer fields computes the same values in the fields it has.
    query_ = requests_[4].name;
    const HitBuffer& extra = res[4].hits;
    const Fields f = requests_[4].req.fields;
    bool same = extra.status[0] == closest.status[0];
    if (f & kFieldT) same = same && bits_equal(extra.t[0], closest.t[0]) && bits_equal(extra.exit(0), closest.exit(0));
    if (f & kFieldId) same = same && extra.id[0] == closest.id[0] && extra.sub[0] == closest.sub[0];
    if (f & kFieldNormal)
      for (int a = 0; a < 3; ++a) same = same && bits_equal(extra.ng[a][0], closest.ng[a][0]);
    if (f & kFieldUV) same = same && bits_equal(extra.u[0], closest.u[0]) && bits_equal(extra.v[0], closest.v[0]);
    if (!same) fail("fields differ from the all-fields closest query");
  }

  Family family_;
  const FamilyCase& c_;
  const char* target_;
  Scene scene_;
  RayBatch rays_;
  bool present_[kTypeCount] = {};
  std::vector<RefAnswer> ref_;
  bool ref_invalid_ = false;
  std::vector<Request> requests_;
  const std::vector<const Variant*>* cfg_ = nullptr;
  Isa isa_ = Isa::kScalar;
  const char* query_ = "";
};

}  // namespace

FamilyCase decode_case(Family family, const std::uint8_t* data, std::size_t size) {
  ByteReader in(data, size);
  FamilyCase c;
  const std::uint8_t flags = in.byte();
  c.extra_fields = (flags >> 1) & kAllFields;
  c.ray = read_ray(in, (flags & 1) != 0);
  do c.prims.push_back(read_primitive(family, in));
  while (!in.empty() && c.prims.size() < static_cast<std::size_t>(kMaxPrimitives));
  return c;
}

std::string encode_case(Family family, const FamilyCase& c) {
  std::string out;
  put_byte(out, static_cast<std::uint8_t>((c.extra_fields & kAllFields) << 1));
  put_ray(out, c.ray);
  for (const AnyPrimitive& p : c.prims) {
    const int index = static_cast<int>(p.index());
    put_byte(out, static_cast<std::uint8_t>(family == Family::kBox ? index : family == Family::kTriangle ? index - 3 : index - 5));
    std::visit(Overloaded{
                   [&](const Box& b) {
                     put_vec3(out, b.lo);
                     put_vec3(out, b.hi);
                   },
                   [&](const Obb& b) {
                     put_vec3(out, b.center);
                     put_vec3(out, b.half);
                     for (int i = 0; i < 3; ++i) put_vec3(out, b.axes[i]);
                   },
                   [&](const Grid& g) {
                     put_vec3(out, g.lo);
                     put_vec3(out, g.hi);
                     for (int a = 0; a < 3; ++a) put_byte(out, static_cast<std::uint8_t>(std::clamp(g.cells[a], 1, kMaxGridCells) - 1));
                   },
                   [&](const Triangle& t) {
                     for (const glm::vec3& v : {t.v0, t.v1, t.v2}) put_vec3(out, v);
                   },
                   [&](const Quad& q) {
                     for (const glm::vec3& v : {q.v0, q.v1, q.v2, q.v3}) put_vec3(out, v);
                   },
                   [&](const Sphere& sp) {
                     put_vec3(out, sp.center);
                     put_raw_float(out, sp.radius);
                   },
                   [&](const Disk& d) {
                     put_vec3(out, d.center);
                     put_vec3(out, d.normal);
                     put_raw_float(out, d.radius);
                   },
                   [&](const Plane& pl) {
                     put_vec3(out, pl.normal);
                     put_raw_float(out, pl.offset);
                   },
                   [&](const Cylinder& cy) {
                     put_vec3(out, cy.p0);
                     put_vec3(out, cy.p1);
                     put_raw_float(out, cy.radius);
                     put_byte(out, cy.caps ? 1 : 0);
                   },
                   [&](const Ellipsoid& e) {
                     put_vec3(out, e.center);
                     put_vec3(out, e.radii);
                     for (int i = 0; i < 3; ++i) put_vec3(out, e.axes[i]);
                   },
                   [&](const Cone& co) {
                     put_vec3(out, co.p0);
                     put_raw_float(out, co.r0);
                     put_vec3(out, co.p1);
                     put_raw_float(out, co.r1);
                     put_byte(out, co.caps ? 1 : 0);
                   },
                   [&](const Quadric& q) {
                     for (float k : q.coef) put_raw_float(out, k);
                     put_vec3(out, q.lo);
                     put_vec3(out, q.hi);
                   },
               },
               p);
  }
  return out;
}

void check_case(Family family, const FamilyCase& c, const char* target) {
  Checker ch(family, c, target);
  ch.run();
}

std::string describe_case(const FamilyCase& c) {
  std::string s = io::describe(c.ray);
  for (std::size_t i = 0; i < c.prims.size(); ++i)
    s += "; #" + std::to_string(i) + " " + std::visit([](const auto& p) { return io::describe(p); }, c.prims[i]);
  return s;
}

}  // namespace isect::fuzz
