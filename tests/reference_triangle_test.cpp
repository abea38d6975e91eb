// Tests of the exact triangle and quad reference (isect/reference.h: triangle, quad, orient3d).
// Hand-built cases derive their answers in the comments from the definitions; randomized cases
// (fixed seeds, printed with the case in hex floats on failure) compare with an independent
// rational evaluation (mpq_class, plane equation and area ratios instead of Möller's formulas) and
// with a long-double Möller test where long double is decisive.
#include "isect/reference.h"

#include <gtest/gtest.h>

#include "isect/io/describe.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace isect {
namespace {

using io::describe;
using ref::ExactTriHit;

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

Ray make_ray(glm::vec3 o, glm::vec3 d, float tnear = 0.0f, float tfar = kMaxFloat) {
  Ray r;
  r.org = o;
  r.dir = d;
  r.tnear = tnear;
  r.tfar = tfar;
  return r;
}

std::string hex(float f) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", static_cast<double>(f));
  return b;
}
std::string hex(const glm::vec3& v) { return "(" + hex(v.x) + "," + hex(v.y) + "," + hex(v.z) + ")"; }
std::string describe_tri(const Triangle& t) { return "triangle " + hex(t.v0) + hex(t.v1) + hex(t.v2); }
std::string describe_quad(const Quad& q) { return "quad " + hex(q.v0) + hex(q.v1) + hex(q.v2) + hex(q.v3); }

/// A plain rational evaluation of the definitions, written differently from the reference: the
/// plane equation gives t, the hit point p gives u and v as area ratios
/// u = ((p − v0) × e2)·ng / ng·ng, v = (e1 × (p − v0))·ng / ng·ng.
struct RationalHit {
  HitStatus status = kMiss;
  mpq_class t, u, v;
  mpq_class ng[3];
};

using Q3 = std::array<mpq_class, 3>;
Q3 q3(const glm::vec3& a) { return {ref::exact(a.x), ref::exact(a.y), ref::exact(a.z)}; }
Q3 operator-(const Q3& a, const Q3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Q3 cross(const Q3& a, const Q3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
mpq_class dot(const Q3& a, const Q3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

RationalHit rational_triangle(const Ray& r, const Triangle& tri) {
  RationalHit h;
  if (!is_valid(r)) {
    h.status = kInvalid;
    return h;
  }
  if (is_degenerate(tri)) return h;
  const Q3 o = q3(r.org);
  const Q3 d = q3({canonical_dir(r.dir.x), canonical_dir(r.dir.y), canonical_dir(r.dir.z)});
  const Q3 v0 = q3(tri.v0), e1 = q3(tri.v1) - v0, e2 = q3(tri.v2) - v0;
  const Q3 ng = cross(e1, e2);
  const mpq_class den = dot(d, ng);
  if (den == 0) return h;
  const mpq_class t = dot(v0 - o, ng) / den;
  if (t < ref::exact(r.tnear) || t > ref::exact(r.tfar)) return h;
  const Q3 p{o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
  const Q3 w = p - v0;
  const mpq_class nn = dot(ng, ng);
  const mpq_class u = dot(cross(w, e2), ng) / nn, v = dot(cross(e1, w), ng) / nn;
  if (u < 0 || v < 0 || u + v > 1) return h;
  h.status = kHit;
  h.t = t;
  h.u = u;
  h.v = v;
  for (int a = 0; a < 3; ++a) h.ng[a] = ng[a];
  return h;
}

/// Expected reference answer from the rational evaluation.
ExactTriHit expected_triangle(const Ray& r, const Triangle& tri, int half = -1) {
  const RationalHit x = rational_triangle(r, tri);
  ExactTriHit h;
  h.status = x.status;
  if (x.status != kHit) return h;
  h.half = half;
  h.t = ref::round_nearest(x.t);
  const mpq_class w = 1 - x.u - x.v;
  h.u = ref::round_nearest(half == 1 ? 1 - x.u : x.u);
  h.v = ref::round_nearest(half == 1 ? 1 - x.v : x.v);
  for (int a = 0; a < 3; ++a) h.ng[a] = ref::round_nearest(x.ng[a]);
  const int zeros = (x.u == 0) + (x.v == 0) + (w == 0);
  h.on_edge = zeros >= 1;
  h.on_vertex = zeros >= 2;
  return h;
}

ExactTriHit expected_quad(const Ray& r, const Quad& q) {
  if (!is_valid(r)) return ExactTriHit{kInvalid};
  if (is_degenerate(q)) return {};
  RationalHit x[2];
  for (int k = 0; k < 2; ++k)
    if (!is_collinear(quad_half(q, k))) x[k] = rational_triangle(r, quad_half(q, k));
  if (x[0].status != kHit && x[1].status != kHit) return {};
  const int half = (x[0].status == kHit && (x[1].status != kHit || x[0].t <= x[1].t)) ? 0 : 1;
  return expected_triangle(r, quad_half(q, half), half);
}

void expect_same(const ExactTriHit& a, const ExactTriHit& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.t, b.t) << std::hexfloat << a.t << " vs " << b.t;
  EXPECT_EQ(a.u, b.u) << std::hexfloat << a.u << " vs " << b.u;
  EXPECT_EQ(a.v, b.v) << std::hexfloat << a.v << " vs " << b.v;
  for (int k = 0; k < 3; ++k) EXPECT_EQ(a.ng[k], b.ng[k]) << "ng[" << k << "] " << std::hexfloat << a.ng[k] << " vs " << b.ng[k];
  EXPECT_EQ(a.on_edge, b.on_edge);
  EXPECT_EQ(a.on_vertex, b.on_vertex);
  EXPECT_EQ(a.half, b.half);
}

// The unit right triangle in z = 0: ng = (1,0,0) × (0,1,0) = (0, 0, 1); the hit point (x, y, 0)
// has u = x, v = y.
const Triangle kRight{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

/// A ray straight down onto z = 0 through (x, y), hitting at t = 1.
Ray down_at(float x, float y) { return make_ray({x, y, 1}, {0, 0, -1}); }

// ---------------------------------------------------------------------------------------------
// Triangle, hand-built

TEST(ReferenceTriangle, InteriorHitHasHandComputedFields) {
  // Triangle (1,0,0), (0,1,0), (0,0,1) lies in x + y + z = 1; ng = (−1,1,0) × (−1,0,1) = (1, 1, 1).
  // The ray t·(1, 2, 4) meets it at 7t = 1: t = 1/7, point (1, 2, 4)/7, and with
  // p = (1−u−v)·v0 + u·v1 + v·v2 = (1−u−v, u, v): u = 2/7, v = 4/7.
  // 1/7 = 0b1.001001001…·2^-3; 23 fraction bits 0010 0100 1001 0010 0100 100 are followed by
  // 1001… (above half), so RN(1/7) = 0x1.24924ap-3, and 2/7, 4/7 are the same times 2 and 4.
  const Triangle tri{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const ExactTriHit h = ref::triangle(make_ray({0, 0, 0}, {1, 2, 4}), tri);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t, 0x1.24924ap-3f);
  EXPECT_EQ(h.u, 0x1.24924ap-2f);
  EXPECT_EQ(h.v, 0x1.24924ap-1f);
  EXPECT_EQ(h.ng, glm::vec3(1, 1, 1));
  EXPECT_FALSE(h.on_edge);
  EXPECT_FALSE(h.on_vertex);
  EXPECT_EQ(h.half, -1);
}

TEST(ReferenceTriangle, ExactTieRoundsToEven) {
  // Same plane x + y + z = 1, origin (2^-24, 2^-25, 0), direction +z (det = 1):
  // t = 1 − 2^-24 − 2^-25 = 1 − 3·2^-25, exactly halfway between the floats 1 − 2^-23 (even
  // significand 2^24 − 2) and 1 − 2^-24 (odd): RN = 1 − 2^-23 = 0x1.fffffcp-1. The hit point is
  // (2^-24, 2^-25, t), so u = 2^-25, v = t (the same tie) and 1 − u − v = 2^-24 > 0.
  const Triangle tri{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const ExactTriHit h = ref::triangle(make_ray({0x1p-24f, 0x1p-25f, 0}, {0, 0, 1}), tri);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t, 0x1.fffffcp-1f);
  EXPECT_EQ(h.u, 0x1p-25f);
  EXPECT_EQ(h.v, 0x1.fffffcp-1f);
  EXPECT_FALSE(h.on_edge);
}

TEST(ReferenceTriangle, RoundsOnceBesideTies) {
  // The same plane and direction. With oz = −2^-100, t = 1 − 3·2^-25 + 2^-100 lies just above the
  // tie of the previous test and rounds up to 1 − 2^-24 = 0x1.fffffep-1, while the hit point's
  // z = t − 2^-100 is the tie itself, so v rounds to even (0x1.fffffcp-1). A quotient truncated to
  // fewer than 100 bits without a sticky bit would turn t into the tie.
  const Triangle tri{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const ExactTriHit up = ref::triangle(make_ray({0x1p-24f, 0x1p-25f, -0x1p-100f}, {0, 0, 1}), tri);
  EXPECT_EQ(up.status, kHit);
  EXPECT_EQ(up.t, 0x1.fffffep-1f);
  EXPECT_EQ(up.u, 0x1p-25f);
  EXPECT_EQ(up.v, 0x1.fffffcp-1f);
  // oz = +2^-100 with o = (2^-25, 0, ·): t = 1 − 2^-25 − 2^-100 lies just below the tie between
  // 1 − 2^-24 (odd) and 1 (even), so it rounds down; the hit point (2^-25, 0, 1 − 2^-25) is on the
  // edge u = 0 and its v is the tie, which goes to 1.
  const ExactTriHit down = ref::triangle(make_ray({0x1p-25f, 0, 0x1p-100f}, {0, 0, 1}), tri);
  EXPECT_EQ(down.status, kHit);
  EXPECT_EQ(down.t, 0x1.fffffep-1f);
  EXPECT_EQ(down.u, 0.0f);
  EXPECT_EQ(down.v, 1.0f);
  EXPECT_TRUE(down.on_edge);
}

TEST(ReferenceTriangle, EdgeHitsAreOnEdge) {
  // (0.5, 0): v = 0 on edge v0–v1; (0, 0.5): u = 0 on v0–v2; (0.25, 0.75): u + v = 1 on v1–v2.
  for (const glm::vec3 p : {glm::vec3(0.5f, 0, 0), glm::vec3(0, 0.5f, 0), glm::vec3(0.25f, 0.75f, 0)}) {
    SCOPED_TRACE(hex(p));
    const ExactTriHit h = ref::triangle(down_at(p.x, p.y), kRight);
    EXPECT_EQ(h.status, kHit);
    EXPECT_EQ(h.t, 1.0f);
    EXPECT_EQ(h.u, p.x);
    EXPECT_EQ(h.v, p.y);
    EXPECT_EQ(h.ng, glm::vec3(0, 0, 1));
    EXPECT_TRUE(h.on_edge);
    EXPECT_FALSE(h.on_vertex);
  }
}

TEST(ReferenceTriangle, SmallestStepBesideEdgeDecides) {
  // y = −2^-149 gives v < 0: a miss; y = +2^-149 is strictly inside (not on an edge).
  EXPECT_EQ(ref::triangle(down_at(0.5f, -0x1p-149f), kRight).status, kMiss);
  const ExactTriHit in = ref::triangle(down_at(0.5f, 0x1p-149f), kRight);
  EXPECT_EQ(in.status, kHit);
  EXPECT_EQ(in.v, 0x1p-149f);
  EXPECT_FALSE(in.on_edge);
  // Beside the hypotenuse: x + y = 1 + 2^-24 misses, 1 − 2^-24 hits.
  EXPECT_EQ(ref::triangle(down_at(0.5f, 0x1.000002p-1f), kRight).status, kMiss);
  EXPECT_EQ(ref::triangle(down_at(0.5f, 0x1.fffffep-2f), kRight).status, kHit);
}

TEST(ReferenceTriangle, VertexHitsAreOnVertex) {
  const glm::vec3 vs[3] = {kRight.v0, kRight.v1, kRight.v2};
  for (const glm::vec3 p : vs) {
    SCOPED_TRACE(hex(p));
    const ExactTriHit h = ref::triangle(down_at(p.x, p.y), kRight);
    EXPECT_EQ(h.status, kHit);
    EXPECT_EQ(h.u, p.x);
    EXPECT_EQ(h.v, p.y);
    EXPECT_TRUE(h.on_edge);
    EXPECT_TRUE(h.on_vertex);
  }
}

TEST(ReferenceTriangle, InPlaneAndParallelRaysMiss) {
  // det = dir·ng = 0: in the plane through the interior, along an edge, through a vertex; above it.
  EXPECT_EQ(ref::triangle(make_ray({-1, 0.25f, 0}, {1, 0, 0}), kRight).status, kMiss);
  EXPECT_EQ(ref::triangle(make_ray({-1, 0, 0}, {1, 0, 0}), kRight).status, kMiss);
  EXPECT_EQ(ref::triangle(make_ray({-1, -1, 0}, {1, 1, 0}), kRight).status, kMiss);
  EXPECT_EQ(ref::triangle(make_ray({0.25f, 0.25f, 1}, {1, 0, 0}), kRight).status, kMiss);
  // A zero direction has det = 0 too, even with org inside the triangle.
  EXPECT_EQ(ref::triangle(make_ray({0.25f, 0.25f, 0}, {0, 0, 0}), kRight).status, kMiss);
  // Nearly parallel is not parallel: dz = −2^-126 from height 2^-126 reaches the plane at t = 1,
  // at (0.25 + 0.25, 0.25).
  const ExactTriHit h = ref::triangle(make_ray({0.25f, 0.25f, 0x1p-126f}, {0.25f, 0, -0x1p-126f}), kRight);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.u, 0.5f);
  EXPECT_EQ(h.v, 0.25f);
}

TEST(ReferenceTriangle, TnearAndTfarExactlyAtT) {
  // t = 1 exactly: [tnear, tfar] closed at both ends.
  EXPECT_EQ(ref::triangle(make_ray({0.25f, 0.25f, 1}, {0, 0, -1}, 0, 1), kRight).status, kHit);
  EXPECT_EQ(ref::triangle(make_ray({0.25f, 0.25f, 1}, {0, 0, -1}, 1, 1), kRight).status, kHit);
  EXPECT_EQ(ref::triangle(make_ray({0.25f, 0.25f, 1}, {0, 0, -1}, 0, 0x1.fffffep-1f), kRight).status, kMiss);
  EXPECT_EQ(ref::triangle(make_ray({0.25f, 0.25f, 1}, {0, 0, -1}, 0x1.000002p+0f, 2), kRight).status, kMiss);
  // t = 1/3 exactly (height 1, speed 3); RN(1/3) = 0x1.555556p-2 lies above it, 0x1.555554p-2
  // below it: the bounds are compared with the exact t, not with the rounded one.
  const Ray r = make_ray({0.25f, 0.25f, 1}, {0, 0, -3});
  auto with = [&](float tnear, float tfar) {
    Ray q = r;
    q.tnear = tnear;
    q.tfar = tfar;
    return ref::triangle(q, kRight);
  };
  EXPECT_EQ(with(0, 0x1.555556p-2f).status, kHit);
  EXPECT_EQ(with(0, 0x1.555556p-2f).t, 0x1.555556p-2f);
  EXPECT_EQ(with(0, 0x1.555554p-2f).status, kMiss);
  EXPECT_EQ(with(0x1.555556p-2f, 1).status, kMiss);
  EXPECT_EQ(with(0x1.555554p-2f, 1).status, kHit);
}

TEST(ReferenceTriangle, BackfaceAndBehindOrigin) {
  // From below (dir·ng > 0) it is still a hit; ng is not flipped toward the ray.
  const ExactTriHit b = ref::triangle(make_ray({0.25f, 0.5f, -2}, {0, 0, 1}), kRight);
  EXPECT_EQ(b.status, kHit);
  EXPECT_EQ(b.t, 2.0f);
  EXPECT_EQ(b.u, 0.25f);
  EXPECT_EQ(b.v, 0.5f);
  EXPECT_EQ(b.ng, glm::vec3(0, 0, 1));
  // Reversed winding reverses ng.
  const ExactTriHit w = ref::triangle(down_at(0.25f, 0.5f), Triangle{kRight.v0, kRight.v2, kRight.v1});
  EXPECT_EQ(w.status, kHit);
  EXPECT_EQ(w.ng, glm::vec3(0, 0, -1));
  EXPECT_EQ(w.u, 0.5f);  // u now weights (0, 1, 0)
  EXPECT_EQ(w.v, 0.25f);
  // The plane lies behind the origin at t = −1: a hit only when tnear allows it.
  EXPECT_EQ(ref::triangle(make_ray({0.25f, 0.25f, 1}, {0, 0, 1}), kRight).status, kMiss);
  const ExactTriHit n = ref::triangle(make_ray({0.25f, 0.25f, 1}, {0, 0, 1}, -2, 0), kRight);
  EXPECT_EQ(n.status, kHit);
  EXPECT_EQ(n.t, -1.0f);
}

TEST(ReferenceTriangle, HugeAndTinyCoordinates) {
  // Scaled by 2^100 (≈ 1.3e30): t = 2^100, u = v = 1/4, ng = (0, 0, 2^200) overflows to +inf.
  const float big = 0x1p100f;
  const Triangle huge{{0, 0, 0}, {big, 0, 0}, {0, big, 0}};
  const ExactTriHit h = ref::triangle(make_ray({big / 4, big / 4, big}, {0, 0, -1}), huge);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.t, big);
  EXPECT_EQ(h.u, 0.25f);
  EXPECT_EQ(h.v, 0.25f);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, kInf));
  // Scaled by 2^-100: ng = 2^-200 rounds to +0; t from height 2^-100 at speed 2^40 is 2^-140, a
  // subnormal float, exact.
  const float tiny = 0x1p-100f;
  const Triangle small{{0, 0, 0}, {tiny, 0, 0}, {0, tiny, 0}};
  const ExactTriHit s = ref::triangle(make_ray({tiny / 4, tiny / 2, tiny}, {0, 0, -0x1p40f}), small);
  EXPECT_EQ(s.status, kHit);
  EXPECT_EQ(s.t, 0x1p-140f);
  EXPECT_EQ(s.u, 0.25f);
  EXPECT_EQ(s.v, 0.5f);
  EXPECT_EQ(s.ng, glm::vec3(0, 0, 0));
  // At speed 2^100 the exact t = 2^-200 is positive but rounds to 0; tnear = 2^-149 is past it.
  const Ray fast = make_ray({tiny / 4, tiny / 2, tiny}, {0, 0, -big});
  const ExactTriHit f = ref::triangle(fast, small);
  EXPECT_EQ(f.status, kHit);
  EXPECT_EQ(f.t, 0.0f);
  Ray late = fast;
  late.tnear = 0x1p-149f;
  EXPECT_EQ(ref::triangle(late, small).status, kMiss);
  // Decimal 1e30 and 1e-30 (not powers of two), against the plain rational evaluation below: a
  // huge triangle seen from the origin along its rounded centroid (t ≈ 1), and a tiny one along
  // its centroid times 1e30 (t ≈ 1e-30).
  for (const float scale : {1e30f, 1e-30f}) {
    const Triangle tri{glm::vec3(1, -1, 3) * scale, glm::vec3(-2, 1, 1) * scale, glm::vec3(1, 2, -1) * scale};
    const glm::vec3 centroid = (tri.v0 + tri.v1 + tri.v2) / 3.0f;
    const Ray r = make_ray({0, 0, 0}, scale < 1 ? centroid * 1e30f : centroid);
    SCOPED_TRACE(describe(r) + " " + describe_tri(tri));
    const ExactTriHit d = ref::triangle(r, tri);
    EXPECT_EQ(d.status, kHit);
    expect_same(d, expected_triangle(r, tri));
  }
}

TEST(ReferenceTriangle, SubnormalDirectionComponentsReadAsZero) {
  // Origin above the edge x = 0 (u = 0). dx = −2^-130 reads as −0: the ray stays on the edge and
  // hits; dx = −2^-126 is normal and moves x to −2^-126 at t = 1: a miss.
  const ExactTriHit h = ref::triangle(make_ray({0, 0.5f, 1}, {-0x1p-130f, 0, -1}), kRight);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.u, 0.0f);
  EXPECT_TRUE(h.on_edge);
  EXPECT_EQ(ref::triangle(make_ray({0, 0.5f, 1}, {-0x1p-126f, 0, -1}), kRight).status, kMiss);
  // An all-subnormal direction is a zero direction (valid ray, det = 0).
  const ExactTriHit z = ref::triangle(make_ray({0.25f, 0.25f, 1}, {0x1p-140f, 0x1p-140f, -0x1p-127f}), kRight);
  EXPECT_EQ(z.status, kMiss);
}

TEST(ReferenceTriangle, NanAndInfRaysAreInvalid) {
  const Quad square{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (int field = 0; field < 8; ++field) {
    for (const float bad : {kNan, kInf, -kInf}) {
      Ray r = down_at(0.25f, 0.25f);
      float* f[8] = {&r.org.x, &r.org.y, &r.org.z, &r.dir.x, &r.dir.y, &r.dir.z, &r.tnear, &r.tfar};
      *f[field] = bad;
      SCOPED_TRACE(describe(r));
      const ExactTriHit h = ref::triangle(r, kRight);
      EXPECT_EQ(h.status, kInvalid);
      EXPECT_EQ(h.t, 0.0f);
      EXPECT_EQ(ref::quad(r, square).status, kInvalid);
    }
  }
  EXPECT_EQ(ref::triangle(make_ray({0.25f, 0.25f, 1}, {0, 0, -1}, 2, 1), kRight).status, kInvalid);
  // Invalid wins over degenerate.
  EXPECT_EQ(ref::triangle(make_ray({0, 0, 0}, {0, 0, kNan}), Triangle{}).status, kInvalid);
}

TEST(ReferenceTriangle, DegenerateTrianglesMiss) {
  const Ray r = down_at(0, 0);
  EXPECT_EQ(ref::triangle(r, Triangle{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}).status, kMiss);
  EXPECT_EQ(ref::triangle(r, Triangle{{-1, -1, 0}, {1, 1, 0}, {2, 2, 0}}).status, kMiss);
  EXPECT_EQ(ref::triangle(r, Triangle{{-1, -1, 0}, {1, 1, 0}, {1, 1, 0}}).status, kMiss);
  EXPECT_EQ(ref::triangle(r, Triangle{{-1, -1, 0}, {1, 0, 0}, {0, kNan, 0}}).status, kMiss);
  EXPECT_EQ(ref::triangle(r, Triangle{{-1, -1, 0}, {kInf, 0, 0}, {0, 1, 0}}).status, kMiss);
}

// A sliver that is_collinear calls collinear although it is not: in double, 1 − 2^60 and 2 − 2^60
// both round to −2^60, so the z component of the cross product, ax·by − ay·bx, is −2^60 + 2^60 = 0;
// exactly it is (1 − 2^60) − (2 − 2^60) = −1. The predicate is the definition, so every ray misses.
const Triangle kFalseCollinear{{0x1p60f, 0, 0}, {1, 1, 0}, {2, 1, 0}};

TEST(ReferenceTriangle, CollinearPredicateIsTheDefinition) {
  ASSERT_TRUE(is_collinear(kFalseCollinear));
  // Not collinear exactly: a point off the plane z = 0 has non-zero orientation.
  ASSERT_NE(ref::orient3d(kFalseCollinear.v0, kFalseCollinear.v1, kFalseCollinear.v2, {0, 0, 1}), 0);
  // (1.5, 1) lies on the edge v1–v2 (y = 1, x ∈ [1, 2]).
  EXPECT_EQ(ref::triangle(down_at(1.5f, 1), kFalseCollinear).status, kMiss);
}

// ---------------------------------------------------------------------------------------------
// Quad, hand-built

// The unit square: half 0 = (v0, v1, v3) covers x + y ≤ 1, half 1 = (v2, v3, v1) x + y ≥ 1, and the
// quad's (u, v) is (x, y) on both.
const Quad kSquare{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};

TEST(ReferenceQuad, DiagonalTieGoesToHalfZero) {
  // (0.25, 0.75) is on the diagonal v1–v3: both halves hit at t = 1; the tie goes to half 0, whose
  // barycentrics (u, v) = (0.25, 0.75) have u + v = 1 (its edge v1–v3).
  const ExactTriHit h = ref::quad(down_at(0.25f, 0.75f), kSquare);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.half, 0);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.u, 0.25f);
  EXPECT_EQ(h.v, 0.75f);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, 1));
  EXPECT_TRUE(h.on_edge);
  EXPECT_FALSE(h.on_vertex);
  // The diagonal's ends are vertices of both halves.
  const ExactTriHit c = ref::quad(down_at(1, 0), kSquare);
  EXPECT_EQ(c.half, 0);
  EXPECT_TRUE(c.on_vertex);
  EXPECT_EQ(c.u, 1.0f);
  EXPECT_EQ(c.v, 0.0f);
}

TEST(ReferenceQuad, HalfOneMapsBarycentricsToQuadUv) {
  // (0.75, 0.5) in half 1 = (v2, v3, v1): p = v2 + u'·(v3 − v2) + v'·(v1 − v2) = (1 − u', 1 − v'),
  // so u' = 0.25, v' = 0.5 and the quad reports (1 − u', 1 − v') = (0.75, 0.5). Its ng is
  // (v3 − v2) × (v1 − v2) = (−1, 0, 0) × (0, −1, 0) = (0, 0, 1).
  const ExactTriHit h = ref::quad(down_at(0.75f, 0.5f), kSquare);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.half, 1);
  EXPECT_EQ(h.u, 0.75f);
  EXPECT_EQ(h.v, 0.5f);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, 1));
  EXPECT_FALSE(h.on_edge);
  // v2 itself: u' = v' = 0 → (1, 1), a vertex.
  const ExactTriHit c = ref::quad(down_at(1, 1), kSquare);
  EXPECT_EQ(c.half, 1);
  EXPECT_EQ(c.u, 1.0f);
  EXPECT_EQ(c.v, 1.0f);
  EXPECT_TRUE(c.on_vertex);
  // (2^-30, 1) is on the top edge, in half 1 only (x + y > 1): u' = 1 − 2^-30, which is not a
  // float. 1 − u' computed exactly is 2^-30; rounding u' first (to 1) would give 0.
  const ExactTriHit e = ref::quad(down_at(0x1p-30f, 1), kSquare);
  EXPECT_EQ(e.half, 1);
  EXPECT_EQ(e.u, 0x1p-30f);
  EXPECT_EQ(e.v, 1.0f);
  EXPECT_EQ(ref::quad(down_at(1.5f, 0.5f), kSquare).status, kMiss);
}

TEST(ReferenceQuad, ClosestHalfWinsOnFoldedQuad) {
  // v2 lifted to (1, 1, 1): half 1 lies in z = x + y − 1. A = (0.75, 0.75, 0.5) is on half 1,
  // B = (0.25, 0.25, 0) on half 0. From A + (A − B) toward B the ray meets A at t = 1, B at t = 2.
  const Quad folded{{0, 0, 0}, {1, 0, 0}, {1, 1, 1}, {0, 1, 0}};
  const Ray ab = make_ray({1.25f, 1.25f, 1}, {-0.5f, -0.5f, -0.5f});
  const ExactTriHit h = ref::quad(ab, folded);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.half, 1);
  EXPECT_EQ(h.t, 1.0f);
  EXPECT_EQ(h.u, 0.75f);
  EXPECT_EQ(h.v, 0.75f);
  // ng of half 1: (v3 − v2) × (v1 − v2) = (−1, 0, −1) × (0, −1, −1) = (0·−1 − (−1)(−1), −1·0 − (−1)(−1), (−1)(−1) − 0) = (−1, −1, 1).
  EXPECT_EQ(h.ng, glm::vec3(-1, -1, 1));
  Ray late = ab;
  late.tnear = 1.5f;
  const ExactTriHit l = ref::quad(late, folded);
  EXPECT_EQ(l.half, 0);
  EXPECT_EQ(l.t, 2.0f);
  EXPECT_EQ(l.u, 0.25f);
  EXPECT_EQ(l.v, 0.25f);
  // The reverse ray meets B first.
  const ExactTriHit b = ref::quad(make_ray({-0.25f, -0.25f, -0.5f}, {0.5f, 0.5f, 0.5f}), folded);
  EXPECT_EQ(b.half, 0);
  EXPECT_EQ(b.t, 1.0f);
}

TEST(ReferenceQuad, CollinearHalfIsSkipped) {
  // Half 0 = (v0, v1, v3) is the false-collinear sliver above, half 1 = (v2, v3, v1) a proper
  // triangle sharing the edge v1–v3 (y = 1). A ray through that edge would tie and go to half 0
  // if half 0 took part; skipped, it goes to half 1. In half 1, (1.5, 1) is the midpoint of v3–v1:
  // u' = v' = 1/2 → quad (1/2, 1/2); ng = (v3 − v2) × (v1 − v2) = (0.5, −1, 0) × (−0.5, −1, 0) = (0, 0, −1).
  const Quad q{kFalseCollinear.v0, kFalseCollinear.v1, {1.5f, 2, 0}, kFalseCollinear.v2};
  ASSERT_TRUE(is_collinear(quad_half(q, 0)));
  ASSERT_FALSE(is_degenerate(q));
  const ExactTriHit h = ref::quad(down_at(1.5f, 1), q);
  EXPECT_EQ(h.status, kHit);
  EXPECT_EQ(h.half, 1);
  EXPECT_EQ(h.u, 0.5f);
  EXPECT_EQ(h.v, 0.5f);
  EXPECT_EQ(h.ng, glm::vec3(0, 0, -1));
  EXPECT_TRUE(h.on_edge);
}

TEST(ReferenceQuad, DegenerateQuadsMiss) {
  const Ray r = down_at(0.25f, 0.25f);
  EXPECT_EQ(ref::quad(r, Quad{}).status, kMiss);
  EXPECT_EQ(ref::quad(r, Quad{{0, 0, 0}, {1, 1, 0}, {2, 2, 0}, {3, 3, 0}}).status, kMiss);
  Quad n = kSquare;
  n.v2.x = kNan;  // v2 is not in half 0, but a non-finite coordinate makes the whole quad degenerate
  EXPECT_EQ(ref::quad(r, n).status, kMiss);
  // In-plane ray along the diagonal: det = 0 for both halves.
  EXPECT_EQ(ref::quad(make_ray({-1, 2, 0}, {1, -1, 0}), kSquare).status, kMiss);
}

// ---------------------------------------------------------------------------------------------
// orient3d

TEST(ReferenceOrient3d, SignsOfExactCases) {
  const glm::vec3 o{0, 0, 0}, x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  EXPECT_EQ(ref::orient3d(o, x, y, z), 1);   // det of the identity
  EXPECT_EQ(ref::orient3d(o, y, x, z), -1);  // one swap
  EXPECT_EQ(ref::orient3d(x, y, o, z), 1);   // cyclic shift of the first three: even
  EXPECT_EQ(ref::orient3d(o, x, y, {0.5f, 0.5f, 0}), 0);
  // The smallest possible offset from the plane decides.
  EXPECT_EQ(ref::orient3d(o, x, y, {0.5f, 0.5f, 0x1p-149f}), 1);
  EXPECT_EQ(ref::orient3d(o, x, y, {0.5f, 0.5f, -0x1p-149f}), -1);
  // Coplanar points of z = x with the largest float (float evaluation overflows to inf). The
  // normal (b − a) × (c − a) = (m, 0, m) × (0, 1, 0) = (−m, 0, m): z above x is positive.
  const float m = kMaxFloat;
  EXPECT_EQ(ref::orient3d(o, {m, 0, m}, {0, 1, 0}, {3, 5, 3}), 0);
  EXPECT_EQ(ref::orient3d(o, {m, 0, m}, {0, 1, 0}, {3, 5, 0x1.800002p+1f}), 1);
  EXPECT_EQ(ref::orient3d(o, {m, 0, m}, {0, 1, 0}, {3, 5, 0x1.7ffffep+1f}), -1);
  // Repeated points.
  EXPECT_EQ(ref::orient3d(x, x, y, z), 0);
}

TEST(ReferenceOrient3d, RejectsNonFinite) {
  EXPECT_THROW(ref::orient3d({0, 0, 0}, {kNan, 0, 0}, {0, 1, 0}, {0, 0, 1}), std::invalid_argument);
  EXPECT_THROW(ref::orient3d({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, -kInf}), std::invalid_argument);
}

TEST(ReferenceOrient3d, AgreesWithIntegerDeterminant) {
  // Small integers times a common power of two (the determinant scales by its cube, keeping its
  // sign) and a common offset where the sums stay exact: int64 determinant is exact.
  const std::uint64_t seed = 0x5eed7001;
  std::mt19937_64 rng(seed);
  int zeros = 0;
  for (int i = 0; i < 5000; ++i) {
    long long p[4][3];
    for (auto& pt : p)
      for (long long& c : pt) c = static_cast<long long>(rng() % 9) - 4;
    const float scale = std::ldexp(1.0f, static_cast<int>(rng() % 200) - 100);
    const float offset = static_cast<float>(rng() % 3) * scale * 16.0f;
    auto vec = [&](int k) {
      return glm::vec3(p[k][0] * scale + offset, p[k][1] * scale + offset, p[k][2] * scale + offset);
    };
    long long a[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a[r][c] = p[r + 1][c] - p[0][c];
    const long long det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                          a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                          a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    const int expected = (det > 0) - (det < 0);
    zeros += expected == 0;
    ASSERT_EQ(ref::orient3d(vec(0), vec(1), vec(2), vec(3)), expected)
        << "seed " << seed << " case " << i << ": " << hex(vec(0)) << hex(vec(1)) << hex(vec(2)) << hex(vec(3));
  }
  EXPECT_GT(zeros, 100);  // the coplanar cases are exercised
}

// ---------------------------------------------------------------------------------------------
// Randomized

struct Sampler {
  std::mt19937_64 rng;
  explicit Sampler(std::uint64_t seed) : rng(seed) {}
  float uniform(float a, float b) { return a + (b - a) * std::uniform_real_distribution<float>(0.0f, 1.0f)(rng); }
  float coarse(int lo, int hi) { return static_cast<float>(std::uniform_int_distribution<int>(lo * 4, hi * 4)(rng)) * 0.25f; }
  float value(int lo, int hi) { return (rng() & 1) ? coarse(lo, hi) : uniform(static_cast<float>(lo), static_cast<float>(hi)); }
  glm::vec3 point(int range) { return {value(-range, range), value(-range, range), value(-range, range)}; }
  /// Half coarse (many exact edge and vertex hits, axis-parallel and in-plane rays), half random.
  Triangle triangle(int range) { return {point(range), point(range), point(range)}; }
  /// A ray from around the region; most are aimed at a vertex, an edge point or an interior point
  /// (float rounding of the aim keeps only some of them exactly on the boundary).
  Ray ray(int range, const glm::vec3* v, int nv) {
    Ray r;
    r.org = point(2 * range);
    for (int a = 0; a < 3; ++a) r.dir[a] = (rng() % 8 == 0) ? 0.0f : value(-2, 2);
    const unsigned k = rng() % 4;
    if (k != 0) {
      const glm::vec3 a = v[rng() % nv], b = v[rng() % nv], c = v[rng() % nv];
      glm::vec3 p = a;
      if (k == 2) p = 0.5f * (a + b);
      if (k == 3) {
        const float s = uniform(0, 1), t = uniform(0, 1 - s);
        p = a + s * (b - a) + t * (c - a);
      }
      const float speed = (rng() & 1) ? 1.0f : coarse(1, 4);
      r.dir = (p - r.org) * speed;
    }
    if (rng() % 4 == 0) {
      r.tnear = coarse(-1, 1);
      r.tfar = r.tnear + coarse(0, 2);
    }
    return r;
  }
};

TEST(ReferenceTriangleRandom, AgreesWithRationalEvaluation) {
  const std::uint64_t seed = 0x5eed7002;
  Sampler s(seed);
  int hits = 0, edges = 0, vertices = 0;
  for (int i = 0; i < 6000; ++i) {
    const Triangle tri = s.triangle(2);
    const glm::vec3 v[3] = {tri.v0, tri.v1, tri.v2};
    const Ray r = s.ray(2, v, 3);
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r) + " " + describe_tri(tri));
    const ExactTriHit h = ref::triangle(r, tri);
    expect_same(h, expected_triangle(r, tri));
    if (::testing::Test::HasFailure()) return;
    hits += h.status == kHit;
    edges += h.on_edge;
    vertices += h.on_vertex;
  }
  EXPECT_GT(hits, 1500);
  EXPECT_GT(edges, 200);
  EXPECT_GT(vertices, 100);
}

TEST(ReferenceQuadRandom, AgreesWithRationalEvaluation) {
  const std::uint64_t seed = 0x5eed7003;
  Sampler s(seed);
  int halves[2] = {0, 0}, edges = 0;
  for (int i = 0; i < 4000; ++i) {
    Quad q;
    if (s.rng() & 1) {
      // Planar: a parallelogram-like quad v3 = v0 + v2 − v1 (exact with coarse values), or random.
      q.v0 = s.point(2);
      q.v1 = s.point(2);
      q.v2 = s.point(2);
      q.v3 = q.v0 + q.v2 - q.v1;
    } else {
      q = Quad{s.point(2), s.point(2), s.point(2), s.point(2)};
    }
    const glm::vec3 v[4] = {q.v0, q.v1, q.v2, q.v3};
    const Ray r = s.ray(2, v, 4);
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r) + " " + describe_quad(q));
    const ExactTriHit h = ref::quad(r, q);
    expect_same(h, expected_quad(r, q));
    if (::testing::Test::HasFailure()) return;
    if (h.status == kHit) ++halves[h.half];
    edges += h.on_edge;
  }
  EXPECT_GT(halves[0], 500);
  EXPECT_GT(halves[1], 500);
  EXPECT_GT(edges, 100);
}

/// Möller–Trumbore in long double: about 40 more bits than float, decisive away from ties.
struct LongDoubleHit {
  bool hit;
  long double t, margin;
};
LongDoubleHit long_double_moller(const Ray& r, const Triangle& tri) {
  using L = long double;
  const L d[3] = {canonical_dir(r.dir.x), canonical_dir(r.dir.y), canonical_dir(r.dir.z)};
  const L e1[3] = {L(tri.v1.x) - tri.v0.x, L(tri.v1.y) - tri.v0.y, L(tri.v1.z) - tri.v0.z};
  const L e2[3] = {L(tri.v2.x) - tri.v0.x, L(tri.v2.y) - tri.v0.y, L(tri.v2.z) - tri.v0.z};
  const L s[3] = {L(r.org.x) - tri.v0.x, L(r.org.y) - tri.v0.y, L(r.org.z) - tri.v0.z};
  const L p[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
  const L q[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
  const L det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
  const L u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
  const L v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
  const L t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
  const L scale = std::max(std::fabs(t), L(1));
  const L margin = std::min({u, v, 1 - u - v, (t - r.tnear) / scale, (r.tfar - t) / scale});
  return {margin >= 0, t, margin};
}

TEST(ReferenceTriangleRandom, AgreesWithLongDoubleMollerWhereItIsAccurate) {
  const std::uint64_t seed = 0x5eed7004;
  std::mt19937_64 rng(seed);
  auto uni = [&](float a, float b) { return a + (b - a) * std::uniform_real_distribution<float>(0, 1)(rng); };
  int compared = 0, hits = 0, exact_t = 0;
  for (int i = 0; i < 20000; ++i) {
    // Well-conditioned: random float vertices in a cube, rays aimed at barycentric (b1, b2) in
    // [−0.25, 1.25]² from a distance, so hits and misses are both common and det is not small.
    const Triangle tri{{uni(-4, 4), uni(-4, 4), uni(-4, 4)}, {uni(-4, 4), uni(-4, 4), uni(-4, 4)},
                       {uni(-4, 4), uni(-4, 4), uni(-4, 4)}};
    const float b1 = uni(-0.25f, 1.25f), b2 = uni(-0.25f, 1.25f);
    const glm::vec3 target = tri.v0 + b1 * (tri.v1 - tri.v0) + b2 * (tri.v2 - tri.v0);
    Ray r = make_ray({uni(-8, 8), uni(-8, 8), uni(-8, 8)}, {});
    r.dir = target - r.org;
    r.tnear = uni(-0.5f, 0.5f);
    r.tfar = uni(0.5f, 2.0f);
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + describe(r) + " " + describe_tri(tri));
    const glm::vec3 e1 = tri.v1 - tri.v0, e2 = tri.v2 - tri.v0, ng = glm::vec3(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
    const float len = std::sqrt(ng.x * ng.x + ng.y * ng.y + ng.z * ng.z) * std::sqrt(r.dir.x * r.dir.x + r.dir.y * r.dir.y + r.dir.z * r.dir.z);
    if (std::fabs(r.dir.x * ng.x + r.dir.y * ng.y + r.dir.z * ng.z) < 0.05f * len) continue;  // grazing
    const LongDoubleHit l = long_double_moller(r, tri);
    if (std::fabs(l.margin) < 1e-9L) continue;  // too close to a boundary for long double to decide
    const ExactTriHit h = ref::triangle(r, tri);
    ++compared;
    ASSERT_EQ(h.status, l.hit ? kHit : kMiss);
    if (!l.hit) continue;
    ++hits;
    const float tl = static_cast<float>(l.t);
    ASSERT_LE(std::llabs(ref::ulp_diff(h.t, tl)), 1) << std::hexfloat << h.t << " vs " << tl;
    exact_t += h.t == tl;
  }
  EXPECT_GT(compared, 10000);
  EXPECT_GT(hits, 2000);
  EXPECT_GT(exact_t, hits * 99 / 100);
}

TEST(ReferenceTriangleSpeed, ReportsMicrosecondsPerCall) {
  // Not a pass/fail test of speed: prints the cost of one call so docs/reference.md can quote it.
  Sampler s(0x5eed7005);
  std::vector<Ray> rays;
  std::vector<Triangle> tris;
  std::vector<Quad> quads;
  for (int i = 0; i < 20000; ++i) {
    tris.push_back(s.triangle(4));
    const glm::vec3 v[3] = {tris.back().v0, tris.back().v1, tris.back().v2};
    rays.push_back(s.ray(4, v, 3));
    quads.push_back(Quad{tris.back().v0, tris.back().v1, tris.back().v1 + tris.back().v2 - tris.back().v0, tris.back().v2});
  }
  // Process CPU time: the build machine is shared, so wall time would measure the neighbours.
  auto now = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
  int hits = 0;
  const double t0 = now();
  for (std::size_t i = 0; i < rays.size(); ++i) hits += ref::triangle(rays[i], tris[i]).status == kHit;
  const double t1 = now();
  for (std::size_t i = 0; i < rays.size(); ++i) hits += ref::quad(rays[i], quads[i]).status == kHit;
  const double t2 = now();
  const double n = static_cast<double>(rays.size());
  std::printf("reference speed: triangle %.2f us/call, quad %.2f us/call (%.0f%% hits)\n", (t1 - t0) * 1e6 / n,
              (t2 - t1) * 1e6 / n, 50.0 * hits / n);
  EXPECT_GT(hits, 0);
}

}  // namespace
}  // namespace isect
