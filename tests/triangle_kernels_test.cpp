// Triangle and quad kernels through the registry: bit-identity across widths in every query mode,
// known answers, agreement with a long-double Möller formula, watertightness on closed meshes with
// shared vertices, the quad halves and (u, v) mapping, mixed scenes, and the one-ray × M block.
#include <gtest/gtest.h>

#include <glm/vec2.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "isect/dispatch.h"
#include "isect/embree/ftz.h"
#include "isect/io/describe.h"
#include "isect/quad.h"
#include "isect/triangle.h"
#include "isect/triangle_block.h"

namespace isect {
namespace {

using io::describe;

constexpr std::uint64_t kSeed = 20261213;
constexpr const char* kPolicies[] = {"moller", "pluecker", "watertight", "baldwin_weber", "moller_double"};

std::string hex(float x) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", static_cast<double>(x));
  return b;
}
std::string hex(const glm::vec3& v) { return "(" + hex(v.x) + "," + hex(v.y) + "," + hex(v.z) + ")"; }
std::string describe_tri(const Triangle& t) { return "triangle " + hex(t.v0) + " " + hex(t.v1) + " " + hex(t.v2); }

bool same_bits(const void* a, const void* b, std::size_t bytes) { return std::memcmp(a, b, bytes) == 0; }
bool same_float(float a, float b) { return same_bits(&a, &b, 4); }

/// Distance in ulps between two finite floats of any sign.
std::int64_t ulp_distance(float a, float b) {
  auto key = [](float x) {
    std::int32_t i;
    std::memcpy(&i, &x, 4);
    return i < 0 ? -static_cast<std::int64_t>(i & 0x7fffffff) : static_cast<std::int64_t>(i);
  };
  const std::int64_t d = key(a) - key(b);
  return d < 0 ? -d : d;
}

const Variant& variant(const std::string& name) {
  const Variant* v = find_variant(name);
  if (!v) throw std::runtime_error("no variant " + name);
  return *v;
}

/// Trace one scene with the triangle and quad variants of one policy (others: defaults).
TraceResult trace(const Scene& s, const RayBatch& rays, TraceRequest req, Isa isa, const std::string& policy) {
  std::vector<const Variant*> chosen;
  if (!s.triangles.empty()) chosen.push_back(&variant("triangle." + policy));
  if (!s.quads.empty()) chosen.push_back(&variant("quad." + policy));
  TraceResult r;
  trace_scene(s, rays, req, isa, chosen, r);
  return r;
}

// --- Scenes and rays -------------------------------------------------------------------------------

glm::vec3 lerp(const glm::vec3& a, const glm::vec3& b, float s) { return a + s * (b - a); }

/// The surface of the octahedron |x| + |y| + |z| = n subdivided into 8n² triangles whose vertices
/// are the lattice points, each placed once by place(x, y, z): shared vertices, closed, wound
/// consistently.
template <class Place>
Mesh octahedron(int n, Place place) {
  Mesh m;
  std::map<std::tuple<int, int, int>, std::int32_t> index;
  auto vid = [&](int x, int y, int z) {
    const auto key = std::make_tuple(x, y, z);
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    m.vertices.push_back(place(x, y, z));
    return index[key] = static_cast<std::int32_t>(m.vertices.size() - 1);
  };
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) {
        auto p = [&](int i, int j) { return vid(sx * (n - i - j), sy * i, sz * j); };
        const bool flip = sx * sy * sz < 0;
        auto add = [&](std::int32_t a, std::int32_t b, std::int32_t c) {
          m.faces.push_back(flip ? std::array<std::int32_t, 3>{a, c, b} : std::array<std::int32_t, 3>{a, b, c});
        };
        for (int i = 0; i < n; ++i)
          for (int j = 0; i + j < n; ++j) {
            add(p(i, j), p(i + 1, j), p(i, j + 1));
            if (i + j <= n - 2) add(p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
          }
      }
  return m;
}

/// The surface of the cube [−n, n]³ as quads over the even lattice points, each point placed once
/// by place(x, y, z) (shared vertices; non-planar quads when place() is not affine).
template <class Place>
std::vector<Quad> cube_quads(int n, Place place) {
  std::vector<Quad> out;
  for (int a = 0; a < 3; ++a)
    for (int s : {-1, 1})
      for (int u = -n; u < n; u += 2)
        for (int v = -n; v < n; v += 2) {
          auto at = [&](int uu, int vv) {
            int c[3];
            c[a] = s * n;
            c[(a + 1) % 3] = uu;
            c[(a + 2) % 3] = vv;
            return place(c[0], c[1], c[2]);
          };
          out.push_back(Quad{at(u, v), at(u + 2, v), at(u + 2, v + 2), at(u, v + 2)});
        }
  return out;
}

/// A deterministic per-lattice-point placement: scale, a radial wobble, an offset, rounded once.
auto wobbly(float scale, glm::vec3 offset, float wobble) {
  return [=](int x, int y, int z) {
    const std::uint32_t h = static_cast<std::uint32_t>(x * 73856093) ^ static_cast<std::uint32_t>(y * 19349663) ^
                            static_cast<std::uint32_t>(z * 83492791);
    const float w = 1.0f + wobble * (static_cast<float>(h % 1000u) / 1000.0f - 0.5f);
    return glm::vec3(static_cast<float>(x) * scale * w + offset.x, static_cast<float>(y) * scale * w + offset.y,
                     static_cast<float>(z) * scale * w + offset.z);
  };
}

/// Frozen: v1 − v0 overflows to −inf in float, so the float normal formula meets inf · 0 (NaN);
/// the exact normal is (0, 0, −2·max²), whose float is (0, 0, −inf).
const Triangle kOverflowingEdge{{0x1.fffffep127f, 0, 0}, {-0x1.fffffep127f, 0, 0}, {0, 0x1.fffffep127f, 0}};

/// Random triangles and quads of every awkward kind, a small mesh, degenerate ones.
Scene surface_scene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  auto p = [&] { return glm::vec3(u(rng), u(rng), u(rng)); };
  Scene s;
  for (int k = 0; k < 14; ++k) s.add(Triangle{p(), p(), p()});
  s.add(Triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});             // axis-aligned, dyadic
  s.add(Triangle{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}});             // the same, other winding
  s.add(Triangle{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}});             // collinear: degenerate
  s.add(Triangle{{0, 0, 0}, {1, 0, std::nanf("")}, {0, 1, 0}});  // NaN vertex: degenerate
  const float big = 0x1p40f, small = 0x1p-60f;
  s.add(Triangle{p() * big, p() * big, p() * big});
  s.add(Triangle{p() * small, p() * small, p() * small});
  s.add(Triangle{glm::vec3(0x1p24f, 0, 0) + p(), glm::vec3(0x1p24f, 0, 0) + p(), glm::vec3(0x1p24f, 0, 0) + p()});
  s.add(octahedron(2, wobbly(0.75f, {0.1f, -0.2f, 0.3f}, 0.2f)));
  for (int k = 0; k < 6; ++k) {
    const glm::vec3 a = p(), e1 = p() * 0.5f, e2 = p() * 0.5f;
    s.add(Quad{a, a + e1, a + e1 + e2, a + e2});                 // planar (up to rounding)
    s.add(Quad{p(), p(), p(), p()});                             // anything
  }
  s.add(Quad{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  s.add(Quad{{0, 0, 1}, {1, 0, 1}, {2, 0, 1}, {0, 1, 1}});       // half 0 collinear? no: v0, v1, v3 fine
  s.add(Quad{{0, 0, 2}, {1, 0, 2}, {0.5f, 1, 2}, {2, 0, 2}});    // half 0 = (v0, v1, v3) collinear
  s.add(Quad{{0, 0, 3}, {0, 0, 3}, {0, 0, 3}, {0, 0, 3}});       // degenerate
  s.add(kOverflowingEdge);                                         // the normal's double fallback
  return s;
}

/// The triangles a ray can aim at: every triangle and every quad half.
std::vector<Triangle> targets(const Scene& s) {
  std::vector<Triangle> t = s.triangles.items;
  for (const Quad& q : s.quads.items) {
    t.push_back(quad_half(q, 0));
    t.push_back(quad_half(q, 1));
  }
  return t;
}

float extent(const Triangle& t) {
  const glm::vec3 d[3] = {t.v1 - t.v0, t.v2 - t.v0, t.v2 - t.v1};
  float m = 0.0f;
  for (const glm::vec3& e : d) m = std::fmax(m, std::fmax(std::fabs(e.x), std::fmax(std::fabs(e.y), std::fabs(e.z))));
  return m;
}

/// Rays that break triangle kernels: through edges (float lerps of two vertices), exactly through
/// vertices, parallel to the plane and inside it, axis directions with ±0, subnormal components,
/// tfar at the hit, invalid rays; sized to each target (huge and tiny triangles too).
RayBatch hostile_rays(std::uint64_t seed, std::size_t n, const std::vector<Triangle>& tris) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), unit(0.0f, 1.0f);
  std::uniform_int_distribution<std::size_t> pick_tri(0, tris.size() - 1);
  std::uniform_int_distribution<int> pick(0, 11);
  RayBatch rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Triangle& t = tris[pick_tri(rng)];
    const float size = all_finite(t.v0) && all_finite(t.v1) && all_finite(t.v2)
                           ? std::fmin(std::fmax(extent(t), 0x1p-100f), 0x1p100f)  // extent() can overflow
                           : 1.0f;
    const glm::vec3 v[3] = {t.v0, t.v1, t.v2};
    glm::vec3 target;
    const int mode = pick(rng);
    const int a = static_cast<int>(unit(rng) * 2.999f), b = (a + 1 + static_cast<int>(unit(rng) * 1.999f)) % 3;
    if (mode <= 2) target = lerp(v[a], v[b], unit(rng));            // (near) an edge
    else if (mode <= 4) target = v[a];                                // a vertex, exactly
    else {
      float w1 = unit(rng), w2 = unit(rng);
      if (w1 + w2 > 1) w1 = 1 - w1, w2 = 1 - w2;
      target = t.v0 + w1 * (t.v1 - t.v0) + w2 * (t.v2 - t.v0);
    }
    Ray r;
    r.org = target + size * 3.0f * glm::vec3(u(rng), u(rng), u(rng));
    r.dir = target - r.org;
    if (mode == 6) r.dir = v[b] - v[a];                               // parallel to the plane
    if (mode == 7) {                                                  // inside the plane
      r.org = v[a];
      r.dir = v[b] - v[a];
      r.tnear = -2;
    }
    if (mode == 8) {                                                  // axis direction, ±0 elsewhere
      const int ax = static_cast<int>(unit(rng) * 2.999f);
      r.dir = glm::vec3(unit(rng) < 0.5f ? 0.0f : -0.0f, unit(rng) < 0.5f ? 0.0f : -0.0f,
                        unit(rng) < 0.5f ? 0.0f : -0.0f);
      r.dir[ax] = unit(rng) < 0.5f ? 1.0f : -1.0f;
      r.org = target;
      r.org[ax] = target[ax] - r.dir[ax] * size * 2.0f;
    }
    if (mode == 9) r.dir[static_cast<int>(unit(rng) * 2.999f)] = unit(rng) < 0.5f ? 0x1p-140f : -0x1p-130f;
    if (mode == 10) r.tfar = 1.0f;                                   // the target at exactly tfar
    if (mode == 11) r.tnear = 1.0f, r.tfar = 1.0f;
    if (i % 61 == 3) r.org.x = std::nanf("");
    if (i % 67 == 5) r.dir.z = __builtin_huge_valf();
    if (i % 71 == 7) std::swap(r.tnear, r.tfar), r.tnear += 1.0f;
    rays.set(i, r);
  }
  return rays;
}

// --- Bit-identity across widths ---------------------------------------------------------------------

TEST(TriangleKernels, IdenticalAcrossIsasInEveryQueryMode) {
  const Scene scene = surface_scene(kSeed);
  const RayBatch rays = hostile_rays(kSeed, 4000, targets(scene));
  for (const char* policy : kPolicies) {
    for (Query q : {Query::kClosest, Query::kAny, Query::kAll, Query::kCount}) {
      const TraceRequest req{q, q == Query::kAny || q == Query::kCount ? Fields{0} : kAllFields};
      const TraceResult ref = trace(scene, rays, req, Isa::kScalar, policy);
      for (Isa isa : kAllIsas) {
        if (isa == Isa::kScalar) continue;
        if (!isa_supported(isa)) {
          std::printf("[ SKIPPED  ] %s: %s not supported on this CPU\n", policy, std::string(isa_name(isa)).c_str());
          continue;
        }
        const TraceResult got = trace(scene, rays, req, isa, policy);
        SCOPED_TRACE(std::string(policy) + " " + std::string(isa_name(isa)) + " query " + std::string(query_name(q)) +
                     " seed " + std::to_string(kSeed));
        for (std::size_t i = 0; i < rays.size(); ++i) {
          ASSERT_EQ(got.hits.status[i], ref.hits.status[i]) << "ray " << i << " " << describe(rays.get(i));
          if (q == Query::kClosest && ref.hits.status[i] == kHit) {
            ASSERT_TRUE(same_float(got.hits.t[i], ref.hits.t[i])) << "ray " << i << " " << describe(rays.get(i));
            ASSERT_EQ(got.hits.id[i], ref.hits.id[i]);
            ASSERT_EQ(got.hits.sub[i], ref.hits.sub[i]);
            for (int a = 0; a < 3; ++a) ASSERT_TRUE(same_float(got.hits.ng[a][i], ref.hits.ng[a][i]));
            ASSERT_TRUE(same_float(got.hits.u[i], ref.hits.u[i])) << "ray " << i << " " << describe(rays.get(i));
            ASSERT_TRUE(same_float(got.hits.v[i], ref.hits.v[i])) << "ray " << i << " " << describe(rays.get(i));
          }
          if (q == Query::kCount) ASSERT_EQ(got.hits.count[i], ref.hits.count[i]);
        }
        ASSERT_EQ(got.all.size(), ref.all.size());
        for (std::size_t k = 0; k < ref.all.size(); ++k)
          ASSERT_TRUE(same_bits(&got.all[k], &ref.all[k], sizeof(HitRecord))) << "record " << k;
      }
    }
  }
}

TEST(TriangleKernels, HitsStayInsideTheIntervalAndAreNeverNaN) {
  const Scene scene = surface_scene(kSeed + 1);
  const RayBatch rays = hostile_rays(kSeed + 1, 6000, targets(scene));
  for (const char* policy : kPolicies) {
    const TraceResult r = trace(scene, rays, TraceRequest{Query::kAll, kAllFields}, best_isa(), policy);
    std::size_t hits = 0;
    for (const HitRecord& h : r.all) {
      const Ray ray = rays.get(h.ray);
      SCOPED_TRACE(std::string(policy) + " seed " + std::to_string(kSeed + 1) + " " + describe(ray));
      ASSERT_TRUE(is_valid(ray));
      ASSERT_FALSE(std::isnan(h.t));
      ASSERT_EQ(h.t, h.t_exit);
      ASSERT_GE(h.t, ray.tnear);
      ASSERT_LE(h.t, ray.tfar);
      ASSERT_TRUE(h.u >= 0.0f && h.u <= 1.0f) << h.u;
      ASSERT_TRUE(h.v >= 0.0f && h.v <= 1.0f) << h.v;
      ASSERT_FALSE(std::isnan(h.ng.x) || std::isnan(h.ng.y) || std::isnan(h.ng.z));
      ++hits;
    }
    EXPECT_GT(hits, rays.size() / 4) << policy;  // the rays aim at the primitives
  }
}

// The kernels never touch MXCSR; with FTZ/DAZ on (as Embree recommends) nothing changes where no
// input or intermediate is subnormal (docs/semantics.md).
TEST(TriangleKernels, SameBitsUnderFtzDazWithoutSubnormals) {
  std::mt19937_64 rng(kSeed + 7);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  Scene s;
  for (int k = 0; k < 12; ++k) s.add(Triangle{{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}});
  for (int k = 0; k < 6; ++k)
    s.add(Quad{{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}});
  s.add(octahedron(3, wobbly(0.5f, {0.25f, 0.5f, -0.125f}, 0.2f)));
  RayBatch rays(2000);
  for (std::size_t i = 0; i < rays.size(); ++i)
    rays.set(i, Ray{{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 0, kMaxFloat});
  for (const char* policy : kPolicies)
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      for (Query q : {Query::kClosest, Query::kAll}) {
        const TraceRequest req{q, kAllFields};
        const TraceResult plain = trace(s, rays, req, isa, policy);
        TraceResult flushed;
        {
          embree::ScopedFtzDaz ftz;
          ASSERT_TRUE(embree::ftz_daz_enabled());
          flushed = trace(s, rays, req, isa, policy);
        }
        SCOPED_TRACE(std::string(policy) + " " + std::string(isa_name(isa)) + " seed " + std::to_string(kSeed + 7));
        ASSERT_EQ(plain.hits.status, flushed.hits.status);
        ASSERT_EQ(plain.hits.t.size(), flushed.hits.t.size());
        for (std::size_t i = 0; i < plain.hits.t.size(); ++i) {
          ASSERT_TRUE(same_float(plain.hits.t[i], flushed.hits.t[i])) << i;
          ASSERT_TRUE(same_float(plain.hits.u[i], flushed.hits.u[i])) << i;
          ASSERT_TRUE(same_float(plain.hits.v[i], flushed.hits.v[i])) << i;
        }
        ASSERT_EQ(plain.all.size(), flushed.all.size());
        for (std::size_t k = 0; k < plain.all.size(); ++k)
          ASSERT_TRUE(same_bits(&plain.all[k], &flushed.all[k], sizeof(HitRecord))) << k;
      }
    }
}

// --- Known answers ---------------------------------------------------------------------------------

template <class P>
void expect_known_answers(const char* name) {
  SCOPED_TRACE(name);
  const Triangle tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const float kMax = kMaxFloat;
  struct Case {
    const char* what;
    Ray ray;
    bool hit;
    float t, u, v;
  };
  const Case cases[] = {
      {"interior from above", Ray{{0.25f, 0.25f, 1}, {0, 0, -1}, 0, kMax}, true, 1, 0.25f, 0.25f},
      {"interior from below (two-sided)", Ray{{0.25f, 0.5f, -2}, {0, 0, 1}, 0, kMax}, true, 2, 0.25f, 0.5f},
      {"outside", Ray{{1, 1, 1}, {0, 0, -1}, 0, kMax}, false, 0, 0, 0},
      {"edge v0-v1", Ray{{0.5f, 0, 1}, {0, 0, -1}, 0, kMax}, true, 1, 0.5f, 0},
      {"edge v0-v2", Ray{{0, 0.75f, 1}, {0, 0, -1}, 0, kMax}, true, 1, 0, 0.75f},
      {"edge v1-v2", Ray{{0.5f, 0.5f, 1}, {0, 0, -1}, 0, kMax}, true, 1, 0.5f, 0.5f},
      {"vertex v0", Ray{{0, 0, 1}, {0, 0, -1}, 0, kMax}, true, 1, 0, 0},
      {"vertex v1", Ray{{1, 0, 1}, {0, 0, -1}, 0, kMax}, true, 1, 1, 0},
      {"vertex v2", Ray{{0, 1, 1}, {0, 0, -1}, 0, kMax}, true, 1, 0, 1},
      {"parallel above", Ray{{0, 0, 1}, {1, 0, 0}, 0, kMax}, false, 0, 0, 0},
      {"inside the plane", Ray{{-1, 0.25f, 0}, {1, 0, 0}, -10, kMax}, false, 0, 0, 0},
      {"zero direction on the triangle", Ray{{0.25f, 0.25f, 0}, {0, 0, 0}, 0, kMax}, false, 0, 0, 0},
      {"segment ends before", Ray{{0.25f, 0.25f, 1}, {0, 0, -1}, 0, 0.5f}, false, 0, 0, 0},
      {"tfar exactly at the hit", Ray{{0.25f, 0.25f, 1}, {0, 0, -1}, 0, 1}, true, 1, 0.25f, 0.25f},
      {"tnear exactly at the hit", Ray{{0.25f, 0.25f, 1}, {0, 0, -1}, 1, 1}, true, 1, 0.25f, 0.25f},
      {"segment starts after", Ray{{0.25f, 0.25f, 1}, {0, 0, -1}, 1.5f, kMax}, false, 0, 0, 0},
      {"behind the origin, negative tnear", Ray{{0.25f, 0.25f, 1}, {0, 0, 1}, -2, kMax}, true, -1, 0.25f, 0.25f},
      {"behind the origin, tnear 0", Ray{{0.25f, 0.25f, 1}, {0, 0, 1}, 0, kMax}, false, 0, 0, 0},
      {"oblique", Ray{{-0.75f, 0.25f, 2}, {0.5f, 0, -1}, 0, kMax}, true, 2, 0.25f, 0.25f},
      {"subnormal x read as zero", Ray{{0.25f, 0.25f, 1}, {0x1p-140f, -0x1p-130f, -1}, 0, kMax}, true, 1, 0.25f, 0.25f},
  };
  for (const Case& c : cases) {
    const SingleHit h = intersect_triangle<P>(c.ray, tri);
    EXPECT_EQ(h.hit, c.hit) << c.what << ": " << describe(c.ray);
    if (!h.hit || !c.hit) continue;
    EXPECT_EQ(h.t, c.t) << c.what;
    EXPECT_EQ(h.u, c.u) << c.what;
    EXPECT_EQ(h.v, c.v) << c.what;
    EXPECT_EQ(h.ng, glm::vec3(0, 0, 1)) << c.what;  // (v1 − v0) × (v2 − v0), not flipped toward the ray
  }
  // Degenerate triangles miss, whatever the ray.
  const Ray down{{0.25f, 0.25f, 1}, {0, 0, -1}, 0, kMax};
  const float nan = std::nanf(""), inf = __builtin_huge_valf();
  for (const Triangle& d : {Triangle{{0, 0, 0}, {1, 1, 0}, {2, 2, 0}}, Triangle{{0, 0, 0}, {0, 0, 0}, {0, 1, 0}},
                            Triangle{{0, 0, 0}, {1, 0, nan}, {0, 1, 0}}, Triangle{{0, 0, 0}, {inf, 0, 0}, {0, 1, 0}},
                            Triangle{{0.25f, 0.25f, 0}, {0.25f, 0.25f, 0}, {0.25f, 0.25f, 0}}})
    EXPECT_FALSE(intersect_triangle<P>(down, d).hit) << describe_tri(d);
}

TEST(TriangleKernels, OverflowingNormalsAreInfiniteNotNaN) {
  EXPECT_EQ(triangle_normal(kOverflowingEdge), glm::vec3(0.0f, 0.0f, -__builtin_huge_valf()));
  // Products that overflow on both sides of a subtraction (inf − inf in float).
  const Triangle products{{-0x1.28814ap+60f, -0x1.9ad88ep+60f, 0x1.44cdc8p+63f},
                          {0x1.b4bb84p+62f, -0x1.595b98p+63f, -0x1.728aa2p+63f},
                          {0x1.d9cbacp+63f, -0x1.3fae0ep+64f, -0x1.0a78c2p+65f}};
  for (const Triangle& t : {kOverflowingEdge, products}) {
    const glm::vec3 n = triangle_normal(t);
    EXPECT_FALSE(std::isnan(n.x) || std::isnan(n.y) || std::isnan(n.z)) << describe_tri(t) << " ng " << hex(n);
  }
  // A hit on the first one (moller_double finds it), with the same normal.
  const Ray down{{0, 0x1p100f, 1}, {0, 0, -1}, 0, kMaxFloat};
  const SingleHit h = intersect_triangle<TriangleMollerDouble>(down, kOverflowingEdge);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.ng, triangle_normal(kOverflowingEdge));
}

TEST(TriangleKernels, KnownHitsAndMisses) {
  expect_known_answers<TriangleMoller>("triangle.moller");
  expect_known_answers<TrianglePluecker>("triangle.pluecker");
  expect_known_answers<TriangleWatertight>("triangle.watertight");
  expect_known_answers<TriangleBaldwinWeber>("triangle.baldwin_weber");
  expect_known_answers<TriangleMollerDouble>("triangle.moller_double");
}

TEST(TriangleKernels, InvalidRaysAndDegenerateTrianglesThroughDispatch) {
  Scene s;
  s.add(Triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  s.add(Triangle{{0, 0, 0}, {1, 0, std::nanf("")}, {0, 1, 0}});
  s.add(Triangle{{2, 0, 0}, {3, 0, 0}, {4, 0, 0}});  // collinear
  s.add(Quad{{5, 0, 0}, {6, 0, 0}, {7, 0, 0}, {8, 0, 0}});
  s.add(Quad{{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, -__builtin_huge_valf()}});
  RayBatch rays(7);
  rays.set(0, Ray{{0.25f, 0.25f, 5}, {0, 0, -1}, 0, kMaxFloat});
  rays.set(1, Ray{{std::nanf(""), 0.25f, 5}, {0, 0, -1}, 0, kMaxFloat});
  rays.set(2, Ray{{0.25f, 0.25f, 5}, {0, 0, -1}, 0, __builtin_huge_valf()});
  rays.set(3, Ray{{0.25f, 0.25f, 5}, {0, 0, -1}, 2, 1});
  rays.set(4, Ray{{0.25f, 0.25f, 5}, {0, -__builtin_huge_valf(), -1}, 0, kMaxFloat});
  rays.set(5, Ray{{3, 0, 5}, {0, 0, -1}, 0, kMaxFloat});  // only degenerate primitives there
  rays.set(6, Ray{{6, 0, 5}, {0, 0, -1}, 0, kMaxFloat});
  for (const char* policy : kPolicies)
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      SCOPED_TRACE(std::string(policy) + " " + std::string(isa_name(isa)));
      const TraceResult r = trace(s, rays, TraceRequest{Query::kCount, 0}, isa, policy);
      EXPECT_EQ(r.hits.status[0], kHit);
      EXPECT_EQ(r.hits.count[0], 1);  // the quad above it has an infinite vertex: degenerate
      for (int i = 1; i <= 4; ++i) EXPECT_EQ(r.hits.status[i], kInvalid) << i;
      EXPECT_EQ(r.hits.status[5], kMiss);
      EXPECT_EQ(r.hits.status[6], kMiss);
    }
}

// --- Agreement with a long-double Möller formula ----------------------------------------------------

struct RefHit {
  bool hit = false;
  long double t = 0, u = 0, v = 0;
};

RefHit moller_long_double(const Ray& r, const Triangle& tri) {
  using L = long double;
  auto w = [](const glm::vec3& p) { return std::array<L, 3>{p.x, p.y, p.z}; };
  const auto o = w(r.org), d = w(r.dir), a = w(tri.v0), b = w(tri.v1), c = w(tri.v2);
  std::array<L, 3> e1, e2, s;
  for (int k = 0; k < 3; ++k) e1[k] = b[k] - a[k], e2[k] = c[k] - a[k], s[k] = o[k] - a[k];
  auto cross = [](const std::array<L, 3>& x, const std::array<L, 3>& y) {
    return std::array<L, 3>{x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
  };
  auto dot = [](const std::array<L, 3>& x, const std::array<L, 3>& y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  const auto p = cross(d, e2), q = cross(s, e1);
  const L det = dot(e1, p);
  RefHit h;
  if (det == 0) return h;
  h.u = dot(s, p) / det;
  h.v = dot(d, q) / det;
  h.t = dot(e2, q) / det;
  h.hit = h.u >= 0 && h.v >= 0 && h.u + h.v <= 1 && h.t >= r.tnear && h.t <= r.tfar;
  return h;
}

/// Random well-conditioned cases: fat triangles, rays aimed well inside at a steep angle.
std::vector<std::pair<Ray, Triangle>> well_conditioned(std::uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), unit(0.0f, 1.0f);
  std::vector<std::pair<Ray, Triangle>> out;
  while (static_cast<int>(out.size()) < n) {
    const Triangle t{{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}};
    const glm::vec3 ng = triangle_normal(t);
    const float area2 = std::sqrt(ng.x * ng.x + ng.y * ng.y + ng.z * ng.z);
    const glm::vec3 e[3] = {t.v1 - t.v0, t.v2 - t.v0, t.v2 - t.v1};
    float longest = 0.0f;
    for (const glm::vec3& x : e) longest = std::fmax(longest, std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z));
    if (area2 < 0.3f * longest * longest) continue;  // no slivers
    float w1 = 0.1f + 0.8f * unit(rng), w2 = 0.1f + 0.8f * unit(rng);
    if (w1 + w2 > 0.9f) continue;
    const glm::vec3 target = t.v0 + w1 * (t.v1 - t.v0) + w2 * (t.v2 - t.v0);
    const glm::vec3 back{u(rng), u(rng), u(rng)};
    const float len = std::sqrt(back.x * back.x + back.y * back.y + back.z * back.z);
    if (len < 0.2f || std::fabs(back.x * ng.x + back.y * ng.y + back.z * ng.z) < 0.4f * len * area2) continue;
    Ray r;
    r.org = target + back * (0.5f + 3.0f * unit(rng)) / len;
    r.dir = (target - r.org) * (0.5f + 1.5f * unit(rng));
    out.push_back({r, t});
  }
  return out;
}

template <class P>
void expect_close_to_long_double(const char* name, int max_t_ulps, float max_uv_error) {
  const auto cases = well_conditioned(kSeed + 2, 20000);
  std::int64_t worst_t = 0;
  float worst_uv = 0.0f;
  for (const auto& [ray, tri] : cases) {
    const RefHit ref = moller_long_double(ray, tri);
    const SingleHit h = intersect_triangle<P>(ray, tri);
    SCOPED_TRACE(std::string(name) + " seed " + std::to_string(kSeed + 2) + " " + describe(ray) + " " + describe_tri(tri));
    ASSERT_TRUE(ref.hit);
    ASSERT_TRUE(h.hit);
    const std::int64_t dt = ulp_distance(h.t, static_cast<float>(ref.t));
    const float du = std::fabs(h.u - static_cast<float>(ref.u)), dv = std::fabs(h.v - static_cast<float>(ref.v));
    worst_t = std::max(worst_t, dt);
    worst_uv = std::max(worst_uv, std::max(du, dv));
    ASSERT_LE(dt, max_t_ulps) << "t " << hex(h.t) << " reference " << hex(static_cast<float>(ref.t));
    ASSERT_LE(du, max_uv_error);
    ASSERT_LE(dv, max_uv_error);
    // The one shared normal formula, bit for bit.
    const glm::vec3 ng = triangle_normal(tri);
    ASSERT_TRUE(same_float(h.ng.x, ng.x) && same_float(h.ng.y, ng.y) && same_float(h.ng.z, ng.z));
  }
  std::printf("%-24s worst |t - t_ld| %lld ulps, worst |u - u_ld|, |v - v_ld| %g over %zu cases\n", name,
              static_cast<long long>(worst_t), static_cast<double>(worst_uv), cases.size());
}

TEST(TriangleKernels, CloseToALongDoubleMollerOnWellConditionedCases) {
  expect_close_to_long_double<TriangleMoller>("triangle.moller", 16, 0x1p-17f);
  expect_close_to_long_double<TrianglePluecker>("triangle.pluecker", 16, 0x1p-17f);
  expect_close_to_long_double<TriangleWatertight>("triangle.watertight", 16, 0x1p-17f);
  expect_close_to_long_double<TriangleBaldwinWeber>("triangle.baldwin_weber", 16, 0x1p-17f);
  // The header's bound: t within 1 ulp of the correctly rounded t.
  expect_close_to_long_double<TriangleMollerDouble>("triangle.moller_double", 1, 0x1p-23f);
}

// --- Watertightness --------------------------------------------------------------------------------

/// Rays from points inside a closed surface at vertices (exactly), at float lerps of the two
/// vertices of an edge, and at face interiors.
RayBatch leak_rays(std::uint64_t seed, std::size_t n, const std::vector<Triangle>& faces, glm::vec3 center, float spread) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), unit(0.0f, 1.0f);
  std::uniform_int_distribution<std::size_t> pick(0, faces.size() - 1);
  RayBatch rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Triangle& t = faces[pick(rng)];
    const glm::vec3 v[3] = {t.v0, t.v1, t.v2};
    const int a = static_cast<int>(unit(rng) * 2.999f), b = (a + 1) % 3;
    glm::vec3 target;
    switch (i % 3) {
      case 0: target = v[a]; break;
      case 1: target = lerp(v[a], v[b], unit(rng)); break;
      default: {
        float w1 = unit(rng), w2 = unit(rng);
        if (w1 + w2 > 1) w1 = 1 - w1, w2 = 1 - w2;
        target = t.v0 + w1 * (t.v1 - t.v0) + w2 * (t.v2 - t.v0);
      }
    }
    Ray r;
    r.org = center + spread * glm::vec3(u(rng), u(rng), u(rng));
    r.dir = target - r.org;
    rays.set(i, r);
  }
  return rays;
}

/// Rays that hit nothing, by target (leak_rays: vertex, edge, face by index % 3).
struct Leaks {
  std::size_t at[3] = {0, 0, 0};
  std::size_t total() const { return at[0] + at[1] + at[2]; }
  std::string text() const {
    return std::to_string(total()) + " leaks (" + std::to_string(at[0]) + " vertex, " + std::to_string(at[1]) +
           " edge, " + std::to_string(at[2]) + " face rays)";
  }
};

Leaks leaks(const Scene& s, const RayBatch& rays, const std::string& policy, Isa isa) {
  const TraceResult r = trace(s, rays, TraceRequest{Query::kCount, 0}, isa, policy);
  Leaks n;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    EXPECT_NE(r.hits.status[i], kInvalid) << describe(rays.get(i));
    if (r.hits.count[i] == 0) {
      ++n.at[i % 3];
      if (policy == "watertight") ADD_FAILURE() << "leak: " << describe(rays.get(i));
    }
  }
  return n;
}

TEST(TriangleWatertight, NoLeaksAtSharedEdgesAndVertices) {
  struct MeshCase {
    const char* what;
    Mesh mesh;
    glm::vec3 center;
    float spread;
  };
  const MeshCase meshes[] = {
      {"lattice octahedron n=6 (integer coordinates)", octahedron(6, wobbly(1.0f, {0, 0, 0}, 0.0f)), {0, 0, 0}, 1.5f},
      {"wobbled octahedron n=8", octahedron(8, wobbly(0.1374f, {0.3f, -0.7f, 0.11f}, 0.3f)), {0.3f, -0.7f, 0.11f}, 0.2f},
      {"far octahedron n=5", octahedron(5, wobbly(0.731f, {1000.5f, -77.25f, 3.1f}, 0.25f)), {1000.5f, -77.25f, 3.1f}, 0.8f},
  };
  for (const MeshCase& m : meshes) {
    Scene s;
    s.add(m.mesh);
    const RayBatch rays = leak_rays(kSeed + 3, 12000, s.triangles.items, m.center, m.spread);
    for (const char* policy : kPolicies) {
      const Leaks n = leaks(s, rays, policy, best_isa());
      std::printf("%-44s triangle.%-14s %s in %zu rays\n", m.what, policy, n.text().c_str(), rays.size());
      if (std::string(policy) == "watertight") EXPECT_EQ(n.total(), 0u) << m.what << " seed " << kSeed + 3;
    }
    EXPECT_EQ(leaks(s, rays, "watertight", Isa::kScalar).total(), 0u) << m.what;
  }
}

TEST(QuadWatertight, NoLeaksAcrossDiagonalsAndSharedVertices) {
  struct QuadCase {
    const char* what;
    std::vector<Quad> quads;
    glm::vec3 center;
    float spread;
  };
  const QuadCase cases[] = {
      {"lattice cube n=6 (planar quads)", cube_quads(6, wobbly(1.0f, {0, 0, 0}, 0.0f)), {0, 0, 0}, 3.0f},
      {"wobbled cube n=8 (non-planar quads)", cube_quads(8, wobbly(0.0917f, {-0.4f, 0.25f, 0.6f}, 0.35f)),
       {-0.4f, 0.25f, 0.6f}, 0.2f},
  };
  for (const QuadCase& c : cases) {
    Scene s;
    for (const Quad& q : c.quads) s.add(q);
    // Aim at vertices, edges and the diagonals (half 0's third edge is the diagonal v1–v3).
    std::vector<Triangle> halves;
    for (const Quad& q : c.quads) halves.push_back(quad_half(q, 0)), halves.push_back(quad_half(q, 1));
    const RayBatch rays = leak_rays(kSeed + 4, 12000, halves, c.center, c.spread);
    for (const char* policy : kPolicies) {
      const Leaks n = leaks(s, rays, policy, best_isa());
      std::printf("%-44s quad.%-18s %s in %zu rays\n", c.what, policy, n.text().c_str(), rays.size());
      if (std::string(policy) == "watertight") EXPECT_EQ(n.total(), 0u) << c.what << " seed " << kSeed + 4;
    }
  }
}

// --- Quads ------------------------------------------------------------------------------------------

template <class P>
void expect_quad_answers(const char* name) {
  SCOPED_TRACE(name);
  const Quad unit{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  // On the unit square, quad (u, v) is the hit point's (x, y), on both halves.
  for (const glm::vec2 p : {glm::vec2(0.25f, 0.25f), glm::vec2(0.75f, 0.75f), glm::vec2(0.875f, 0.25f),
                            glm::vec2(0.125f, 0.625f), glm::vec2(1, 1), glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0, 1)}) {
    const SingleHit h = intersect_quad<P>(Ray{{p.x, p.y, 2}, {0, 0, -1}, 0, kMaxFloat}, unit);
    ASSERT_TRUE(h.hit) << p.x << "," << p.y;
    EXPECT_EQ(h.t, 2.0f);
    EXPECT_EQ(h.u, p.x);
    EXPECT_EQ(h.v, p.y);
    EXPECT_EQ(h.ng, glm::vec3(0, 0, 1));
  }
  // The diagonal: both halves at the same t; half 0 wins the tie.
  const SingleHit d = intersect_quad<P>(Ray{{0.5f, 0.5f, 1}, {0, 0, -1}, 0, kMaxFloat}, unit);
  ASSERT_TRUE(d.hit);
  EXPECT_EQ(d.u, 0.5f);
  EXPECT_EQ(d.v, 0.5f);
  // A non-planar quad: ng is the normal of the half that was hit.
  const Quad bent{{0, 0, 0}, {1, 0, 0}, {1, 1, 1}, {0, 1, 0}};
  const SingleHit h0 = intersect_quad<P>(Ray{{0.25f, 0.25f, 5}, {0, 0, -1}, 0, kMaxFloat}, bent);
  const SingleHit h1 = intersect_quad<P>(Ray{{0.75f, 0.75f, 5}, {0, 0, -1}, 0, kMaxFloat}, bent);
  ASSERT_TRUE(h0.hit && h1.hit);
  EXPECT_EQ(h0.ng, triangle_normal(quad_half(bent, 0)));
  EXPECT_EQ(h1.ng, triangle_normal(quad_half(bent, 1)));
  EXPECT_EQ(h1.t, 4.5f);
  EXPECT_EQ(h1.u, 0.75f);
  EXPECT_EQ(h1.v, 0.75f);
  // Its diagonal: both halves at t = 5 exactly; the tie goes to half 0, whose normal differs.
  const SingleHit hd = intersect_quad<P>(Ray{{0.5f, 0.5f, 5}, {0, 0, -1}, 0, kMaxFloat}, bent);
  ASSERT_TRUE(hd.hit);
  EXPECT_EQ(hd.t, 5.0f);
  EXPECT_EQ(hd.ng, triangle_normal(quad_half(bent, 0)));
  // A ray crossing both halves of a folded quad at different t reports the closer one.
  const Quad folded{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 0}};  // half 1 = (v2, v3, v1) stands up
  const Ray across{{0.125f, 0.125f, 4}, {0, 0, -1}, 0, kMaxFloat};
  const SingleHit f = intersect_quad<P>(across, folded);
  const SingleHit f1 = intersect_triangle<P>(across, quad_half(folded, 1));
  const SingleHit f0 = intersect_triangle<P>(across, quad_half(folded, 0));
  ASSERT_TRUE(f.hit && f0.hit && f1.hit);
  EXPECT_LT(f1.t, f0.t);
  EXPECT_EQ(f.t, f1.t);
  EXPECT_EQ(f.u, 1.0f - f1.u);
  EXPECT_EQ(f.v, 1.0f - f1.v);
  // A collinear half is missed on its own; the other half still counts.
  const Quad half_line{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}};  // (v0, v1, v3) collinear
  EXPECT_TRUE(intersect_quad<P>(Ray{{1.25f, 0.4f, 1}, {0, 0, -1}, 0, kMaxFloat}, half_line).hit);
  EXPECT_FALSE(intersect_quad<P>(Ray{{0.5f, 0, 1}, {0, 0, -1}, 0, kMaxFloat}, half_line).hit);
}

TEST(QuadKernels, HalvesDiagonalAndUvMapping) {
  expect_quad_answers<TriangleMoller>("quad.moller");
  expect_quad_answers<TrianglePluecker>("quad.pluecker");
  expect_quad_answers<TriangleWatertight>("quad.watertight");
  expect_quad_answers<TriangleBaldwinWeber>("quad.baldwin_weber");
  expect_quad_answers<TriangleMollerDouble>("quad.moller_double");
}

// --- Query modes and mixed scenes -------------------------------------------------------------------

TEST(TriangleKernels, EveryQueryModeOnAFewTriangleScene) {
  Scene s;
  s.add(Triangle{{-1, -1, 1}, {1, -1, 1}, {0, 1, 1}});  // id 0 at z = 1
  s.add(Triangle{{-1, -1, 2}, {0, 1, 2}, {1, -1, 2}});  // id 1 at z = 2, other winding
  Mesh m;                                               // id 2 at z = 3: two faces sharing the edge x = y
  m.vertices = {{-1, -1, 3}, {1, -1, 3}, {1, 1, 3}, {-1, 1, 3}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  s.add(m);
  s.add(Quad{{-1, -1, 4}, {1, -1, 4}, {1, 1, 4}, {-1, 1, 4}});  // id 3 at z = 4
  s.add(Triangle{{-1, -1, 1}, {1, -1, 1}, {0, 1, 1}});          // id 4: a duplicate of id 0
  RayBatch rays(4);
  rays.set(0, Ray{{0, -0.5f, 0}, {0, 0, 1}, 0, kMaxFloat});    // through everything
  rays.set(1, Ray{{0.5f, 0.5f, 0}, {0, 0, 1}, 2.5f, kMaxFloat});  // the mesh's shared edge, then the quad's diagonal
  rays.set(2, Ray{{0.75f, -0.5f, 10}, {0, 0, -1}, 0, 7.5f});    // from above: quad, mesh face 0
  rays.set(3, Ray{{5, 5, 0}, {0, 0, 1}, 0, kMaxFloat});         // nothing
  for (const char* policy : kPolicies)
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      SCOPED_TRACE(std::string(policy) + " " + std::string(isa_name(isa)));
      const TraceResult c = trace(s, rays, TraceRequest{Query::kClosest, kAllFields}, isa, policy);
      ASSERT_EQ(c.hits.status[0], kHit);
      EXPECT_EQ(c.hits.t[0], 1.0f);
      EXPECT_EQ(c.hits.id[0], 0);  // ties with the duplicate: smallest id
      EXPECT_EQ(c.hits.sub[0], -1);
      EXPECT_EQ(c.hits.ng[2][0], 4.0f);
      ASSERT_EQ(c.hits.status[1], kHit);
      EXPECT_EQ(c.hits.t[1], 3.0f);
      EXPECT_EQ(c.hits.id[1], 2);
      EXPECT_EQ(c.hits.sub[1], 0);  // both faces at t = 3: smallest sub-index
      ASSERT_EQ(c.hits.status[2], kHit);
      EXPECT_EQ(c.hits.t[2], 6.0f);
      EXPECT_EQ(c.hits.id[2], 3);
      EXPECT_EQ(c.hits.u[2], 0.875f);
      EXPECT_EQ(c.hits.v[2], 0.25f);
      EXPECT_EQ(c.hits.status[3], kMiss);
      EXPECT_EQ(c.hits.id[3], -1);

      const TraceResult a = trace(s, rays, TraceRequest{Query::kAny, 0}, isa, policy);
      EXPECT_EQ(a.hits.status[0], kHit);
      EXPECT_EQ(a.hits.status[1], kHit);
      EXPECT_EQ(a.hits.status[2], kHit);
      EXPECT_EQ(a.hits.status[3], kMiss);

      const TraceResult n = trace(s, rays, TraceRequest{Query::kCount, 0}, isa, policy);
      EXPECT_EQ(n.hits.count[0], 5);
      EXPECT_EQ(n.hits.count[1], 3);  // two mesh faces on their shared edge, the quad once
      EXPECT_EQ(n.hits.count[2], 2);
      EXPECT_EQ(n.hits.count[3], 0);

      const TraceResult all = trace(s, rays, TraceRequest{Query::kAll, kFieldT | kFieldId}, isa, policy);
      struct Want {
        std::uint32_t ray;
        std::int32_t id, sub;
        float t;
      };
      const Want want[] = {{0, 0, -1, 1}, {0, 4, -1, 1}, {0, 1, -1, 2}, {0, 2, 0, 3}, {0, 3, -1, 4},
                           {1, 2, 0, 3},  {1, 2, 1, 3},  {1, 3, -1, 4}, {2, 3, -1, 6}, {2, 2, 0, 7}};
      ASSERT_EQ(all.all.size(), std::size(want));
      for (std::size_t k = 0; k < std::size(want); ++k) {
        EXPECT_EQ(all.all[k].ray, want[k].ray) << k;
        EXPECT_EQ(all.all[k].id, want[k].id) << k;
        EXPECT_EQ(all.all[k].sub, want[k].sub) << k;
        EXPECT_EQ(all.all[k].t, want[k].t) << k;
        EXPECT_EQ(all.all[k].t_exit, want[k].t) << k;
      }
    }
}

TEST(TriangleKernels, MixedBoxAndTriangleScene) {
  Scene s;
  s.add(Box{{-1, -1, -1}, {1, 1, 1}});                          // id 0: entered at z = −1
  s.add(Triangle{{-2, -2, -3}, {2, -2, -3}, {0, 2, -3}});       // id 1 at z = −3
  s.add(Quad{{-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}});  // id 2 at z = 0, inside the box
  RayBatch rays(3);
  rays.set(0, Ray{{0, 0, -5}, {0, 0, 1}, 0, kMaxFloat});   // triangle first (t = 2), box at 4, quad at 5
  rays.set(1, Ray{{0, 0, -5}, {0, 0, 1}, 2.5f, kMaxFloat});  // box first
  rays.set(2, Ray{{0, 0, 5}, {0, 0, -1}, 0, kMaxFloat});   // box (t = 4), quad (5), triangle (8)
  const Variant* chosen[] = {&variant("triangle.watertight"), &variant("quad.moller_double"), &variant("box.slab_robust")};
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    SCOPED_TRACE(std::string(isa_name(isa)));
    TraceResult c;
    trace_scene(s, rays, TraceRequest{Query::kClosest, kFieldT | kFieldId}, isa, chosen, c);
    EXPECT_EQ(c.hits.id[0], 1);
    EXPECT_EQ(c.hits.t[0], 2.0f);
    EXPECT_EQ(c.hits.id[1], 0);
    EXPECT_EQ(c.hits.t[1], 4.0f);
    EXPECT_EQ(c.hits.id[2], 0);
    TraceResult n;
    trace_scene(s, rays, TraceRequest{Query::kCount, 0}, isa, chosen, n);
    EXPECT_EQ(n.hits.count[0], 3);
    EXPECT_EQ(n.hits.count[1], 2);
    EXPECT_EQ(n.hits.count[2], 3);
    TraceResult all;
    trace_scene(s, rays, TraceRequest{Query::kAll, kFieldT | kFieldId}, isa, chosen, all);
    ASSERT_EQ(all.all.size(), 8u);
    EXPECT_EQ(all.all[0].id, 1);
    EXPECT_EQ(all.all[1].id, 0);
    EXPECT_EQ(all.all[2].id, 2);
    EXPECT_EQ(all.all[2].t, 5.0f);
    // Defaults: triangle.watertight and quad.watertight when none is named.
    TraceResult d;
    trace_scene(s, rays, TraceRequest{Query::kClosest, kFieldT | kFieldId}, isa, {}, d);
    EXPECT_EQ(d.hits.id[0], 1);
  }
  EXPECT_EQ(default_variant(PrimitiveType::kTriangle).name, "triangle.watertight");
  EXPECT_EQ(default_variant(PrimitiveType::kQuad).name, "quad.watertight");
}

TEST(TriangleKernels, RegistryListsEveryVariantWithItsFamily) {
  for (const char* policy : kPolicies) {
    const Variant& t = variant(std::string("triangle.") + policy);
    const Variant& q = variant(std::string("quad.") + policy);
    EXPECT_EQ(t.family, "triangle");
    EXPECT_EQ(q.family, "triangle");
    EXPECT_EQ(t.primitive, PrimitiveType::kTriangle);
    EXPECT_EQ(q.primitive, PrimitiveType::kQuad);
    EXPECT_TRUE(t.contract.isa_identical);
    // Nothing here can promise never to miss a touched triangle or never to report an untouched one.
    EXPECT_FALSE(t.contract.never_false_miss || t.contract.never_false_hit) << policy;
    for (Isa isa : kAllIsas) {
      EXPECT_NE(t.trace[static_cast<int>(isa)], nullptr);
      EXPECT_NE(q.trace[static_cast<int>(isa)], nullptr);
    }
  }
  EXPECT_EQ(primitive_name(PrimitiveType::kTriangle), "triangle");
  EXPECT_EQ(primitive_name(PrimitiveType::kQuad), "quad");
  EXPECT_THROW(triangle_block_function("quad.moller", Isa::kScalar), std::invalid_argument);
  EXPECT_THROW(triangle_block_function("box.slab", Isa::kScalar), std::invalid_argument);
}

// --- One ray × M triangles --------------------------------------------------------------------------

template <class P>
void expect_block_matches_single(const char* name) {
  const Scene scene = surface_scene(kSeed + 5);
  const std::vector<Triangle> tris = targets(scene);  // includes degenerate ones
  const TriangleBlock block(tris);
  const TriangleBlockView view = block.view();
  const RayBatch rays = hostile_rays(kSeed + 5, 400, tris);
  std::vector<float, AlignedAllocator<float>> t(view.count);
  std::vector<std::uint32_t> words(view.count / 32 + 1);
  for (Isa isa : kAllIsas) {
    if (!isa_supported(isa)) continue;
    const TriangleBlockFn fn = triangle_block_function(name, isa);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Ray ray = rays.get(i);
      fn(ray, view, t.data(), words.data());
      for (std::size_t m = 0; m < view.count; ++m) {
        const bool bit = (words[m / 32] >> (m % 32)) & 1u;
        const SingleHit h = m < tris.size() ? intersect_triangle<P>(ray, tris[m]) : SingleHit{};
        if (bit == h.hit && same_float(t[m], h.hit ? h.t : 0.0f)) continue;
        FAIL() << name << " " << isa_name(isa) << " seed " << kSeed + 5 << " slot " << m << " " << describe(ray)
               << (m < tris.size() ? " " + describe_tri(tris[m]) : std::string(" padding")) << ": block bit " << bit
               << " t " << hex(t[m]) << ", single hit " << h.hit << " t " << hex(h.t);
      }
    }
  }
}

TEST(TriangleBlock, MatchesTheSingleRayKernelAtEveryIsa) {
  expect_block_matches_single<TriangleMoller>("triangle.moller");
  expect_block_matches_single<TrianglePluecker>("triangle.pluecker");
  expect_block_matches_single<TriangleWatertight>("triangle.watertight");
  expect_block_matches_single<TriangleBaldwinWeber>("triangle.baldwin_weber");
  expect_block_matches_single<TriangleMollerDouble>("triangle.moller_double");
}

// The registry's scalar path and the header's intersect_triangle() are the same K = 1 code.
TEST(TriangleKernels, DispatchAgreesWithTheScalarEntryPoint) {
  const Scene scene = surface_scene(kSeed + 6);
  const std::vector<Triangle> tris = scene.triangles.items;
  const RayBatch rays = hostile_rays(kSeed + 6, 1500, tris);
  auto check = [&](auto policy_tag, const char* policy) {
    using P = decltype(policy_tag);
    for (std::size_t k = 0; k < tris.size(); ++k) {
      Scene one;
      one.add(tris[k]);
      const TraceResult r = trace(one, rays, TraceRequest{Query::kClosest, kAllFields}, best_isa(), policy);
      for (std::size_t i = 0; i < rays.size(); ++i) {
        const Ray ray = rays.get(i);
        const SingleHit h = intersect_triangle<P>(ray, tris[k]);
        const bool same = (r.hits.status[i] == kHit) == h.hit &&
                          (!h.hit || (same_float(r.hits.t[i], h.t) && same_float(r.hits.u[i], h.u) &&
                                      same_float(r.hits.v[i], h.v) && same_float(r.hits.ng[0][i], h.ng.x) &&
                                      same_float(r.hits.ng[1][i], h.ng.y) && same_float(r.hits.ng[2][i], h.ng.z)));
        ASSERT_TRUE(same) << policy << " seed " << kSeed + 6 << " " << describe(ray) << " " << describe_tri(tris[k]);
      }
    }
  };
  check(TriangleMoller{}, "moller");
  check(TrianglePluecker{}, "pluecker");
  check(TriangleWatertight{}, "watertight");
  check(TriangleBaldwinWeber{}, "baldwin_weber");
  check(TriangleMollerDouble{}, "moller_double");
}

}  // namespace
}  // namespace isect
