// Triangle and quad distributions (see isect/raygen_triangle.h and docs/distributions.md).
//
// Conventions as in raygen.cpp: geometry is drawn in double and rounded to float once; only +, −,
// ×, ÷, sqrt, ldexp, ilogb and nextafter are used. A triangle and a quad are both seen as a
// Shape: up to four vertices, one or two halves (the quad's Embree split) and a list of edges, so
// one set of ray draws serves both. Exact aiming relies on dyadic coordinates: an aim point is a
// combination of vertices with weights k/64, exact in double and (for dyadic vertices) a float,
// and an origin target − k·d is accepted only if every component is a float exactly.
#include "isect/raygen_triangle.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "counter_rng.h"

namespace isect::gen {
namespace {

using detail::cross;
using detail::DVec;
using detail::dot;
using detail::length;
using detail::random_unit;
using detail::Rng;
using detail::to_double;
using detail::to_float;

// Streams of their own, apart from the box family's (0x10 … 0x30, rays 0x100 + those, scenes 0x1000).
constexpr std::uint64_t kStreamTriangle = 0x40, kStreamQuad = 0x50;
constexpr std::uint64_t kStreamRay = 0x100, kStreamTriangleScene = 0x2000;

// ---------------------------------------------------------------------------------------------
// Shapes

/// A triangle or quad as the ray draws see it: finite stand-ins for non-finite coordinates, the
/// halves (vertex indices, counter-clockwise as in primitives.h), the edges and a size.
struct Shape {
  DVec v[4];
  int nv = 3;
  int nhalves = 1;
  int half[2][3] = {{0, 1, 2}, {0, 1, 2}};
  int nedges = 3;
  int edge[5][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 0}, {0, 0}};
  DVec c{0.0};    // centroid of the vertices
  double size = 1.0;
  bool dyadic = false;
};

bool is_dyadic(const glm::vec3* p, int n) {
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      const float x = p[i][a];
      if (!(std::fabs(x) <= 64.0f) || x * 64.0f != std::trunc(x * 64.0f)) return false;
    }
  return true;
}

Shape make_shape(const glm::vec3* p, int n) {
  Shape s;
  s.nv = n;
  s.dyadic = is_dyadic(p, n);
  for (int a = 0; a < 3; ++a) {
    // A non-finite coordinate is replaced near the finite ones so that rays still pass close by.
    double fallback = 0.0;
    for (int i = 0; i < n; ++i)
      if (std::isfinite(p[i][a])) {
        fallback = p[i][a];
        break;
      }
    for (int i = 0; i < n; ++i) s.v[i][a] = std::isfinite(p[i][a]) ? static_cast<double>(p[i][a]) : fallback + i;
  }
  if (n == 4) {
    s.nhalves = 2;
    const int halves[2][3] = {{0, 1, 3}, {2, 3, 1}};
    const int edges[5][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {1, 3}};  // boundary, then the diagonal
    std::copy(&halves[0][0], &halves[0][0] + 6, &s.half[0][0]);
    std::copy(&edges[0][0], &edges[0][0] + 10, &s.edge[0][0]);
    s.nedges = 5;
  }
  DVec sum(0.0);
  for (int i = 0; i < n; ++i) sum += s.v[i];
  s.c = sum / static_cast<double>(n);
  double extent = 0.0, offset = 0.0;
  for (int e = 0; e < s.nedges; ++e) extent = std::max(extent, length(s.v[s.edge[e][1]] - s.v[s.edge[e][0]]));
  for (int a = 0; a < 3; ++a) offset = std::max(offset, std::fabs(s.c[a]));
  // A shape far smaller than its float spacing cannot be approached from a distance of a few sizes.
  s.size = std::max({extent, offset * 0x1p-16, 0x1p-100});
  if (extent == 0.0 && offset == 0.0) s.size = 1.0;
  return s;
}

Shape shape_of(const Triangle& t) {
  const glm::vec3 p[3] = {t.v0, t.v1, t.v2};
  return make_shape(p, 3);
}
Shape shape_of(const Quad& q) {
  const glm::vec3 p[4] = {q.v0, q.v1, q.v2, q.v3};
  return make_shape(p, 4);
}

const DVec& corner(const Shape& s, int h, int k) { return s.v[s.half[h][k]]; }

/// w0·A + w1·B + w2·C for the half's vertices A, B, C (exact for dyadic vertices and weights k/64).
DVec combine(const Shape& s, int h, const double w[3]) {
  return corner(s, h, 0) * w[0] + corner(s, h, 1) * w[1] + corner(s, h, 2) * w[2];
}

DVec normal_of(const Shape& s, int h) {
  return cross(corner(s, h, 1) - corner(s, h, 0), corner(s, h, 2) - corner(s, h, 0));
}

/// Barycentric weights of a point strictly inside: multiples of 1/64 for dyadic shapes.
void interior_weights(Rng& r, bool dyadic, double w[3]) {
  if (dyadic) {
    const int i = 1 + r.below(62);
    const int j = 1 + r.below(63 - i);
    const int k = 64 - i - j;
    const int first = r.below(3);
    const int parts[3] = {i, j, k};
    for (int m = 0; m < 3; ++m) w[(first + m) % 3] = parts[m] / 64.0;
    return;
  }
  double a = r.unit(), b = r.unit();
  if (a + b > 1.0) {
    a = 1.0 - a;
    b = 1.0 - b;
  }
  w[0] = 1.0 - a - b;
  w[1] = a;
  w[2] = b;
}

/// Weights of a point in the half's plane just beyond one of the shape's boundary edges (2 %–50 %
/// of the height beyond it): the weight of the vertex opposite that edge is negative. For quads the
/// diagonal is not a boundary, so half-local vertex 0 (opposite the diagonal) is never the negative one.
void outside_weights(Rng& r, const Shape& s, double w[3]) {
  const int neg = s.nhalves == 2 ? 1 + r.below(2) : r.below(3);
  double wn, wa, wb;
  if (s.dyadic) {
    const int i = 1 + r.below(32);
    const int j = 1 + r.below(63 + i);
    wn = -i / 64.0;
    wa = j / 64.0;
    wb = (64 + i - j) / 64.0;
  } else {
    const double delta = r.uniform(0.02, 0.5), t = r.unit();
    wn = -delta;
    wa = (1.0 + delta) * (1.0 - t);
    wb = 1.0 - wn - wa;
  }
  w[neg] = wn;
  w[(neg + 1) % 3] = wa;
  w[(neg + 2) % 3] = wb;
}

DVec interior_point(Rng& r, const Shape& s, int h) {
  double w[3];
  interior_weights(r, s.dyadic, w);
  return combine(s, h, w);
}

/// Lerp of an edge's two vertices at a fraction k/64 (dyadic) or uniform: exactly on the edge for
/// dyadic shapes. For quads the diagonal v1–v3 is chosen a third of the time.
DVec edge_point(Rng& r, const Shape& s) {
  const int e = s.nhalves == 2 ? (r.one_in(3) ? 4 : r.below(4)) : r.below(3);
  const DVec& a = s.v[s.edge[e][0]];
  const DVec& b = s.v[s.edge[e][1]];
  const double t = s.dyadic ? (1 + r.below(63)) / 64.0 : r.unit();
  return a + (b - a) * t;
}

DVec vertex_point(Rng& r, const Shape& s) { return s.v[r.below(s.nv)]; }

/// An aim point on the closed shape: interior (half), an edge point (a quarter), a vertex (a quarter).
DVec on_shape_point(Rng& r, const Shape& s) {
  const int k = r.below(4);
  if (k == 0) return edge_point(r, s);
  if (k == 1) return vertex_point(r, s);
  return interior_point(r, s, r.below(s.nhalves));
}

DVec outside_point(Rng& r, const Shape& s) {
  double w[3];
  outside_weights(r, s, w);
  return combine(s, r.below(s.nhalves), w);
}

/// a·e1 + b·e2 for the half's edges from its first vertex, small integers a, b not both zero:
/// exactly in the half's plane (d · ng = 0 exactly for dyadic vertices).
DVec in_plane_direction(Rng& r, const Shape& s, int h) {
  const DVec e1 = corner(s, h, 1) - corner(s, h, 0), e2 = corner(s, h, 2) - corner(s, h, 0);
  const double a = r.below(5) - 2.0;
  const double b = a == 0.0 ? r.small_int(2) : r.below(5) - 2.0;
  return e1 * a + e2 * b;
}

// ---------------------------------------------------------------------------------------------
// Rays

double pow2_near(double size) { return std::ldexp(1.0, std::ilogb(size)); }

Ray make(const DVec& o, const DVec& d) {
  Ray ray;
  ray.org = to_float(o);
  ray.dir = to_float(d);
  return ray;
}

/// Ray from o towards target (dir = target − o, times a random power of two).
Ray aimed(Rng& r, const DVec& o, const DVec& target) {
  Ray ray = make(o, target - o);
  const int k = r.below(9) - 4;
  for (int a = 0; a < 3; ++a) ray.dir[a] = std::ldexp(ray.dir[a], k);
  return ray;
}

/// dir = d rounded to float, org = target − k·dir for the largest of k, k/2, k/4, … (24 tries)
/// whose every component is a float exactly: then org + k·dir = target exactly. Returns false
/// (and a rounded origin with the first k) when no such k is found or d is not a float vector.
bool through(const DVec& target, const DVec& d, double k, Ray& ray) {
  ray.dir = to_float(d);
  const DVec df = to_double(ray.dir);
  const double k0 = k;
  if (df == d) {
    for (int m = 0; m < 24; ++m, k *= 0.5) {
      const DVec o = target - df * k;
      const glm::vec3 of = to_float(o);
      if (to_double(of) == o) {
        ray.org = of;
        return true;
      }
    }
  }
  ray.org = to_float(target - df * k0);
  return false;
}

DVec small_int_direction(Rng& r) { return {r.small_int(4), r.small_int(4), r.small_int(4)}; }

/// A power of two of the order of the shape's size, times 1 … 8: the parameter of the aim point.
double aim_k(Rng& r, const Shape& s) { return pow2_near(s.size) * std::ldexp(1.0, r.below(4)); }

Ray uniform_ray(Rng& r, const Shape& s) {
  const DVec o = s.c + detail::uniform3(r, -1.5, 1.5) * s.size;
  const DVec d = random_unit(r);
  return make(o, d * std::ldexp(1.0, r.below(5) - 2));
}

Ray targeted_ray(Rng& r, const Shape& s) {
  const DVec u = random_unit(r);
  const DVec o = s.c + u * (s.size * r.uniform(1.5, 4.5));
  const DVec target = r.coin() ? interior_point(r, s, r.below(s.nhalves)) : outside_point(r, s);
  return aimed(r, o, target);
}

Ray grazing_ray(Rng& r, const Shape& s) {
  Ray ray;
  const int mode = r.below(4);
  if (mode == 0 || mode == 1) {
    // Exactly through an edge point (mode 0) or a vertex (mode 1), from any direction.
    const DVec target = mode == 0 ? edge_point(r, s) : vertex_point(r, s);
    const DVec d = small_int_direction(r);
    through(target, d, aim_k(r, s), ray);
    return ray;
  }
  const int h = r.below(s.nhalves);
  const DVec target = r.coin() ? interior_point(r, s, h) : (r.coin() ? edge_point(r, s) : vertex_point(r, s));
  DVec d = in_plane_direction(r, s, h);
  if (mode == 3) {
    // Nearly parallel: a few ulps off the plane in one component, or tilted by 2^-8 … 2^-40.
    if (r.coin()) {
      glm::vec3 df = to_float(d);
      int a = r.below(3);
      for (int k = 0; k < 2 && df[a] == 0.0f; ++k) a = (a + 1) % 3;
      const int ulps = 1 + r.below(4);
      const float towards = r.coin() ? kMaxFloat : -kMaxFloat;
      for (int k = 0; k < ulps; ++k) df[a] = std::nextafter(df[a], towards);
      d = to_double(df);
    } else {
      const DVec n = normal_of(s, h);
      const double ln = length(n), ld = length(d);
      const double sign = r.sign();
      if (ln > 0.0) d += n * (sign * std::ldexp(ld / ln, -8 - r.below(33)));
    }
  }
  // In the plane (mode 2) the origin stays in the plane too, one or two edge lengths away.
  through(target, d, std::ldexp(1.0, r.below(2)), ray);
  return ray;
}

bool flat_on(const Shape& s, int a) {
  for (int i = 1; i < s.nv; ++i)
    if (s.v[i][a] != s.v[0][a]) return false;
  return true;
}

Ray axis_ray(Rng& r, const Shape& s) {
  bool zero[3] = {false, false, false};
  const int first = r.below(3);
  zero[first] = true;
  if (r.coin()) zero[(first + 1 + r.below(2)) % 3] = true;
  const DVec target = on_shape_point(r, s);
  DVec d;
  for (int a = 0; a < 3; ++a) d[a] = zero[a] ? 0.0 : (r.coin() ? r.small_int(4) : r.small_int(4) * 0.25);
  Ray ray;
  through(target, d, aim_k(r, s), ray);
  for (int a = 0; a < 3; ++a) {
    if (!zero[a]) continue;
    ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    // Mostly keep the target's coordinate (the ray goes through it); else in a vertex's axis plane
    // or anywhere nearby.
    const int where = r.below(8);
    if (where == 0) ray.org[a] = static_cast<float>(s.v[r.below(s.nv)][a]);
    else if (where == 1) ray.org[a] = detail::round_float(s.c[a] + r.uniform(-1.0, 1.0) * s.size);
  }
  if (r.one_in(4)) {
    // The origin on the plane: on the flat axis of an axis-aligned shape, else at the target itself.
    int flat = -1;
    for (int a = 0; a < 3; ++a)
      if (!zero[a] && flat_on(s, a)) flat = a;
    if (flat >= 0) {
      ray.org[flat] = static_cast<float>(s.v[0][flat]);
    } else {
      const glm::vec3 t = to_float(target);
      if (to_double(t) == target) ray.org = t;
    }
  }
  return ray;
}

Ray far_ray(Rng& r, const Shape& s) {
  const DVec u = random_unit(r);
  const DVec o = s.c + u * (s.size * r.octaves(10, 24));
  const DVec target = r.coin() ? interior_point(r, s, r.below(s.nhalves)) : outside_point(r, s);
  if (r.coin()) {
    const DVec d = target - o;
    return make(o, d / length(d));
  }
  return aimed(r, o, target);
}

Ray inside_ray(Rng& r, const Shape& s) {
  // The origin on the shape's plane: inside, on an edge, at a vertex or just outside. Exact for
  // dyadic shapes; otherwise the rounded point, the way a computed hit point is rounded before a
  // secondary ray starts from it.
  const int h = r.below(s.nhalves);
  DVec o;
  switch (r.below(4)) {
    case 0: o = interior_point(r, s, h); break;
    case 1: o = edge_point(r, s); break;
    case 2: o = vertex_point(r, s); break;
    default: {
      double w[3];
      outside_weights(r, s, w);
      o = combine(s, h, w);
      break;
    }
  }
  Ray ray;
  ray.org = to_float(o);
  if (r.one_in(8)) {
    ray.dir = to_float(in_plane_direction(r, s, h));  // within the plane: parallel, a miss
  } else {
    const DVec d = random_unit(r);
    ray.dir = to_float(d * std::ldexp(1.0, r.below(5) - 2));
  }
  return ray;
}

float subnormal(Rng& r) {
  // |x| in [2^-149, 2^-126): below kMinNormal, so read as a signed zero by every kernel.
  const double m = 1.0 + r.unit();
  const float x = detail::round_float(std::ldexp(m, -127 - r.below(23)));
  return r.coin() ? x : -x;
}

Ray degenerate_ray(Rng& r, const Shape& s) {
  const int mode = r.below(4);
  if (mode == 0) {
    // Zero-length direction: a point query, often exactly at the primitive.
    Ray ray = make(r.coin() ? on_shape_point(r, s) : s.c + random_unit(r) * s.size, DVec(0));
    for (int a = 0; a < 3; ++a) ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    return ray;
  }
  Ray ray = targeted_ray(r, s);
  if (mode == 1) {
    const int n = 1 + r.below(3);
    const int first = r.below(3);
    for (int k = 0; k < n; ++k) ray.dir[(first + k) % 3] = subnormal(r);
  }
  return ray;
}

Ray draw(Dist dist, Rng& r, const Shape& s) {
  switch (dist) {
    case Dist::kUniform: return uniform_ray(r, s);
    case Dist::kTargeted: return targeted_ray(r, s);
    case Dist::kGrazing: return grazing_ray(r, s);
    case Dist::kAxis: return axis_ray(r, s);
    case Dist::kFar: return far_ray(r, s);
    case Dist::kScale: return targeted_ray(r, s);  // the shape carries the scale
    case Dist::kInside: return inside_ray(r, s);
    case Dist::kDegenerate: return degenerate_ray(r, s);
    case Dist::kInvalid: return targeted_ray(r, s);
  }
  return Ray{};
}

/// For one ray in eight: a finite tfar at (or one ulp beside) the t where the ray's line crosses
/// the plane of the half it passes through (computed in double; the closest approach to the
/// centroid for a ray parallel to both planes); a quarter of those also set tnear = tfar.
void maybe_end_near(Rng& r, Ray& ray, const Shape& s) {
  if (!r.one_in(8)) return;
  const DVec o = to_double(ray.org);
  const DVec d(canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z));
  double t = std::numeric_limits<double>::quiet_NaN();
  for (int h = 0; h < s.nhalves; ++h) {
    const DVec n = normal_of(s, h);
    const double det = dot(d, n);
    if (det == 0.0) continue;
    const double th = dot(corner(s, h, 0) - o, n) / det;
    if (!std::isfinite(th)) continue;
    // Inside the half by double barycentrics: this is the half the ray meets; else keep looking.
    const DVec p = o + d * th, q = p - corner(s, h, 0);
    const DVec e1 = corner(s, h, 1) - corner(s, h, 0), e2 = corner(s, h, 2) - corner(s, h, 0);
    const double nn = dot(n, n);
    const double u = dot(cross(q, e2), n) / nn, v = dot(cross(e1, q), n) / nn;
    const bool inside = u >= 0.0 && v >= 0.0 && u + v <= 1.0;
    if (std::isnan(t) || inside) t = th;
    if (inside) break;
  }
  if (std::isnan(t)) {
    const double dd = dot(d, d);
    t = dd > 0 ? dot(s.c - o, d) / dd : 0.0;
  }
  float tf = detail::round_float(std::clamp(t, 0.0, static_cast<double>(kMaxFloat)));
  const int nudge = r.below(3) - 1;
  if (nudge < 0) tf = std::nextafter(tf, -kMaxFloat);
  if (nudge > 0) tf = std::nextafter(tf, kMaxFloat);
  tf = std::clamp(tf, ray.tnear, kMaxFloat);
  ray.tfar = tf;
  if (r.one_in(4)) ray.tnear = tf;
}

/// Makes a ray invalid in one of the ways is_valid() rejects (as the box family does).
void corrupt(Rng& r, Ray& ray) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  auto component = [&]() -> float& {
    const int k = r.below(6);
    return k < 3 ? ray.org[k] : ray.dir[k - 3];
  };
  switch (r.below(8)) {
    case 0: component() = nan; break;
    case 1: component() = inf; break;
    case 2: component() = -inf; break;
    case 3: ray.tfar = inf; break;
    case 4: {
      // tnear > tfar, by one ulp or by a lot.
      ray.tnear = detail::round_float(r.uniform(0, 4));
      ray.tfar = r.coin() ? std::nextafter(ray.tnear, -kMaxFloat) : ray.tnear - 1.0f;
      break;
    }
    case 5: ray.tnear = -inf; break;
    case 6:
      if (r.coin()) ray.tnear = nan;
      else ray.tfar = nan;
      break;
    default:
      component() = nan;
      component() = r.coin() ? inf : nan;
      ray.tfar = inf;
      break;
  }
}

Ray finish(Dist d, Rng& r, const Shape& s) {
  Ray ray = draw(d, r, s);
  if (d == Dist::kInvalid) corrupt(r, ray);
  else maybe_end_near(r, ray, s);
  return ray;
}

// ---------------------------------------------------------------------------------------------
// Triangles

DVec dyadic_center(Rng& r) {
  return {(r.below(257) - 128) / 16.0, (r.below(257) - 128) / 16.0, (r.below(257) - 128) / 16.0};
}

/// Offsets of up to ±4 on a 1/16 grid, scaled by 1, 1/2 or 1/4: vertices on a 1/64 grid in ±12.
DVec dyadic_offset(Rng& r, double scale) {
  const DVec k{(r.below(129) - 64) / 16.0, (r.below(129) - 64) / 16.0, (r.below(129) - 64) / 16.0};
  return k * scale;
}

Triangle dyadic_triangle(Rng& r) {
  Triangle t;
  for (int tries = 0; tries < 32; ++tries) {
    const DVec c = dyadic_center(r);
    const double scale = std::ldexp(1.0, -r.below(3));
    t = {to_float(c + dyadic_offset(r, scale)), to_float(c + dyadic_offset(r, scale)),
         to_float(c + dyadic_offset(r, scale))};
    if (!is_collinear(t)) return t;
  }
  return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
}

Triangle general_triangle(Rng& r) {
  Triangle t;
  for (int tries = 0; tries < 32; ++tries) {
    const DVec c = detail::uniform3(r, -8, 8);
    const double h = r.octaves(-3, 3);
    glm::vec3 v[3];
    for (glm::vec3& p : v) {
      const DVec u = random_unit(r);
      p = to_float(c + u * (h * r.uniform(0.3, 1.0)));
    }
    t = {v[0], v[1], v[2]};
    if (!is_collinear(t)) return t;
  }
  return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
}

/// In an axis plane: a dyadic triangle flattened onto it, or a right triangle with legs along the
/// two other axes; a quarter are general dyadic triangles (for ±0 rays at a tilted plane).
Triangle axis_triangle(Rng& r) {
  const int kind = r.below(4);
  if (kind == 3) return dyadic_triangle(r);
  const int a = r.below(3), b = (a + 1) % 3, c = (a + 2) % 3;
  if (kind == 2) {
    const DVec o = dyadic_center(r);
    DVec p1 = o, p2 = o;
    p1[b] += r.small_int(64) / 16.0;
    p2[c] += r.small_int(64) / 16.0;
    Triangle t{to_float(o), to_float(p1), to_float(p2)};
    if (r.coin()) t = {t.v1, t.v2, t.v0};
    return t;
  }
  for (int tries = 0; tries < 32; ++tries) {
    Triangle t = dyadic_triangle(r);
    t.v1[a] = t.v0[a];
    t.v2[a] = t.v0[a];
    if (!is_collinear(t)) return t;
  }
  Triangle t{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  return t;
}

Triangle scale_triangle(Rng& r) {
  const double size = r.octaves(-100, 100), offset = r.octaves(-100, 100);
  const DVec c = random_unit(r) * offset;  // after the two draws above: separate statements
  glm::vec3 v[3];
  for (glm::vec3& p : v) {
    const DVec u = random_unit(r);
    p = to_float(c + u * (size * r.uniform(0.25, 1.0)));
  }
  return {v[0], v[1], v[2]};
}

glm::vec3& vertex_ref(Triangle& t, int i) { return i == 0 ? t.v0 : (i == 1 ? t.v1 : t.v2); }

float bad_float(Rng& r) {
  const float bad[3] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()};
  return bad[r.below(3)];
}

Triangle degenerate_triangle(Rng& r) {
  Triangle t = dyadic_triangle(r);
  switch (r.below(7)) {
    case 0: {  // collinear, exactly: v2 on the line v0–v1 (before, between or beyond)
      const double k = (r.below(49) - 16) / 16.0;
      t.v2 = to_float(to_double(t.v0) + (to_double(t.v1) - to_double(t.v0)) * k);
      break;
    }
    case 1: {  // two vertices equal
      const int i = r.below(3), j = (i + 1 + r.below(2)) % 3;
      vertex_ref(t, j) = vertex_ref(t, i);
      break;
    }
    case 2: t.v1 = t.v2 = t.v0; break;  // a point
    case 3: {                           // a non-finite coordinate
      if (r.coin()) t = general_triangle(r);
      vertex_ref(t, r.below(3))[r.below(3)] = bad_float(r);
      break;
    }
    case 4: {  // a sliver: collinear, then one coordinate of v2 one ulp off the line
      t.v2 = to_float(to_double(t.v0) + (to_double(t.v1) - to_double(t.v0)) * ((r.below(15) + 1) / 16.0));
      const int first = r.below(3);
      for (int k = 0; k < 3; ++k) {
        Triangle s = t;
        const int a = (first + k) % 3;
        s.v2[a] = std::nextafter(s.v2[a], r.coin() ? kMaxFloat : -kMaxFloat);
        if (!is_collinear(s)) {
          t = s;
          break;
        }
      }
      break;
    }
    case 5: {  // nearly collinear: v2 the rounded lerp of v0 and v1 in full precision
      t = general_triangle(r);
      t.v2 = to_float(to_double(t.v0) + (to_double(t.v1) - to_double(t.v0)) * r.uniform(0.1, 0.9));
      break;
    }
    default: {  // subnormal coordinates around 0: a float cross product underflows to zero
      glm::vec3 v[3];
      for (glm::vec3& p : v) p = {subnormal(r), subnormal(r), subnormal(r)};
      t = {v[0], v[1], v[2]};
      break;
    }
  }
  return t;
}

Triangle triangle_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing: return dyadic_triangle(r);
    case Dist::kAxis: return axis_triangle(r);
    case Dist::kScale: return scale_triangle(r);
    case Dist::kDegenerate: return degenerate_triangle(r);
    default: return r.coin() ? dyadic_triangle(r) : general_triangle(r);
  }
}

// ---------------------------------------------------------------------------------------------
// Quads

/// Corners of a square (±8, ±8) each moved by up to 2 on both axes, in the coordinates of two
/// independent vectors: an affine image of a convex quadrilateral, so convex. The moves are less
/// than half the distance from a corner to the other diagonal, which keeps every corner convex.
void quad_coefficients(Rng& r, double alpha[4], double beta[4], bool perturb) {
  const double sa[4] = {-8, 8, 8, -8}, sb[4] = {-8, -8, 8, 8};
  for (int i = 0; i < 4; ++i) {
    alpha[i] = sa[i] + (perturb ? r.below(5) - 2 : 0);
    beta[i] = sb[i] + (perturb ? r.below(5) - 2 : 0);
  }
}

Quad quad_from(const DVec& c, const DVec& e1, const DVec& e2, const double alpha[4], const double beta[4],
               double scale) {
  glm::vec3 v[4];
  for (int i = 0; i < 4; ++i) v[i] = to_float(c + (e1 * alpha[i] + e2 * beta[i]) * scale);
  return {v[0], v[1], v[2], v[3]};
}

/// Exactly planar (all corners in c + span(e1, e2), on a 1/16 grid) or, if !planar, with v2 moved
/// off that plane by a small multiple of e1 × e2.
Quad dyadic_quad(Rng& r, bool planar, int flat_axis = -1) {
  DVec e1, e2;
  for (int tries = 0; tries < 32; ++tries) {
    e1 = DVec{r.below(5) - 2.0, r.below(5) - 2.0, r.below(5) - 2.0};
    e2 = DVec{r.below(5) - 2.0, r.below(5) - 2.0, r.below(5) - 2.0};
    if (flat_axis >= 0) e1[flat_axis] = e2[flat_axis] = 0.0;
    if (cross(e1, e2) != DVec(0.0)) break;
  }
  if (cross(e1, e2) == DVec(0.0)) {
    e1 = DVec(1, 0, 0);
    e2 = DVec(0, 1, 0);
    if (flat_axis >= 0) {
      e1 = e2 = DVec(0.0);
      e1[(flat_axis + 1) % 3] = 1.0;
      e2[(flat_axis + 2) % 3] = 1.0;
    }
  }
  const bool rectangle = flat_axis >= 0 && r.coin();
  if (rectangle) {
    // Edges along the axes of the plane.
    const int b = (flat_axis + 1) % 3, c = (flat_axis + 2) % 3;
    e1 = DVec(0.0);
    e2 = DVec(0.0);
    e1[b] = r.small_int(2);
    e2[c] = r.small_int(2);
  }
  double alpha[4], beta[4];
  quad_coefficients(r, alpha, beta, !rectangle);
  const double scale = std::ldexp(1.0, r.below(3)) / 16.0;
  Quad q = quad_from(dyadic_center(r), e1, e2, alpha, beta, scale);
  if (!planar) q.v2 = to_float(to_double(q.v2) + cross(e1, e2) * (r.small_int(2) * scale));
  return q;
}

DVec orthogonal_unit(Rng& r, const DVec& u) {
  for (int tries = 0; tries < 64; ++tries) {
    DVec w = random_unit(r);
    w -= u * dot(w, u);
    const double l = length(w);
    if (l > 1e-3) return w / l;
  }
  return std::fabs(u.x) < 0.5 ? DVec(0, -u.z, u.y) / std::sqrt(u.y * u.y + u.z * u.z)
                              : DVec(-u.z, 0, u.x) / std::sqrt(u.x * u.x + u.z * u.z);
}

/// Full-precision quad around c of size h: planar up to rounding, or (one in three) non-planar by
/// 5 %–50 % of its size.
Quad general_quad(Rng& r, const DVec& c, double h) {
  const DVec u = random_unit(r), w = orthogonal_unit(r, u);
  double alpha[4], beta[4];
  const double sa[4] = {-1, 1, 1, -1}, sb[4] = {-1, -1, 1, 1};
  for (int i = 0; i < 4; ++i) {
    alpha[i] = sa[i] + r.uniform(-0.25, 0.25);
    beta[i] = sb[i] + r.uniform(-0.25, 0.25);
  }
  Quad q = quad_from(c, u, w, alpha, beta, h);
  if (r.one_in(3)) {
    const double sign = r.sign();
    q.v2 = to_float(to_double(q.v2) + cross(u, w) * (h * sign * r.uniform(0.05, 0.5)));
  }
  return q;
}

Quad general_quad(Rng& r) {
  const DVec c = detail::uniform3(r, -8, 8);
  return general_quad(r, c, r.octaves(-3, 3));
}

Quad scale_quad(Rng& r) {
  const double size = r.octaves(-100, 100), offset = r.octaves(-100, 100);
  const DVec c = random_unit(r) * offset;
  return general_quad(r, c, size * 0.5);
}

glm::vec3& vertex_ref(Quad& q, int i) { return i == 0 ? q.v0 : (i == 1 ? q.v1 : (i == 2 ? q.v2 : q.v3)); }

Quad degenerate_quad(Rng& r) {
  Quad q = dyadic_quad(r, true);
  switch (r.below(8)) {
    case 0: q.v3 = q.v0; break;  // half 0 (v0, v1, v3) collinear: a triangle left
    case 1: q.v3 = q.v1; break;  // both halves collinear
    case 2: {                    // all four corners on a line
      const DVec a = to_double(q.v0), d = to_double(q.v1) - a;
      q.v2 = to_float(a + d * ((r.below(33) - 8) / 16.0));
      q.v3 = to_float(a + d * ((r.below(33) - 8) / 16.0));
      break;
    }
    case 3:  // a non-finite coordinate
      if (r.coin()) q = general_quad(r);
      vertex_ref(q, r.below(4))[r.below(3)] = bad_float(r);
      break;
    case 4: std::swap(q.v2, q.v3); break;  // a bow-tie: the halves face opposite ways
    case 5: q.v1 = q.v2 = q.v3 = q.v0; break;  // a point
    case 6: {  // v2 on the diagonal line v1–v3: half 1 collinear
      const DVec b = to_double(q.v1), d = to_double(q.v3) - b;
      q.v2 = to_float(b + d * ((r.below(17) - 4) / 8.0));
      break;
    }
    default: q.v2 = q.v0; break;  // folded: the two halves coincide with opposite windings
  }
  return q;
}

Quad quad_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing: return dyadic_quad(r, r.coin());
    case Dist::kAxis: return r.below(4) != 0 ? dyadic_quad(r, true, r.below(3)) : dyadic_quad(r, true);
    case Dist::kScale: return scale_quad(r);
    case Dist::kDegenerate: return degenerate_quad(r);
    default: return r.coin() ? dyadic_quad(r, !r.one_in(3)) : general_quad(r);
  }
}

}  // namespace

Triangle triangle_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamTriangle + static_cast<std::uint64_t>(d), prim_index));
  return triangle_of(d, r);
}

Ray triangle_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Triangle& t) {
  Rng r(hash(seed, kStreamRay + kStreamTriangle + static_cast<std::uint64_t>(d), index));
  return finish(d, r, shape_of(t));
}

Quad quad_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamQuad + static_cast<std::uint64_t>(d), prim_index));
  return quad_of(d, r);
}

Ray quad_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Quad& q) {
  Rng r(hash(seed, kStreamRay + kStreamQuad + static_cast<std::uint64_t>(d), index));
  return finish(d, r, shape_of(q));
}

std::vector<Triangle> random_triangles(std::uint64_t seed, int count) {
  std::vector<Triangle> out;
  if (count <= 0) return out;
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    Rng r(hash(seed, kStreamTriangleScene, static_cast<std::uint64_t>(i)));
    const int kind = i == 0 ? 0 : r.below(8);
    const Triangle prev = out.empty() ? Triangle{} : out[static_cast<std::size_t>(r.below(i))];
    const DVec p0 = to_double(prev.v0), p1 = to_double(prev.v1), p2 = to_double(prev.v2);
    Triangle t = dyadic_triangle(r);
    if (kind == 1 || kind == 2 || kind == 3) {
      // Sharing an edge (the same two floats, traversed the other way, as in a consistently wound
      // mesh); the new vertex on the far side, exactly coplanar in two cases of three.
      const int e = r.below(3);
      const glm::vec3 pv[3] = {prev.v0, prev.v1, prev.v2};
      const glm::vec3 a = pv[e], b = pv[(e + 1) % 3];
      const DVec pa = to_double(a), pb = to_double(b), pc = to_double(pv[(e + 2) % 3]);
      glm::vec3 apex = t.v2;
      if (kind != 3) {
        // a + α(b − a) − β(c − a), α, β multiples of 1/8: exact, in the plane, across the edge.
        const double alpha = r.below(17) / 8.0 - 0.5, beta = (1 + r.below(8)) / 8.0;
        const DVec exact = pa + (pb - pa) * alpha - (pc - pa) * beta;
        if (to_double(to_float(exact)) == exact) apex = to_float(exact);  // else not coplanar: keep the random apex
      }
      t = {b, a, apex};
      if (is_collinear(t)) t = {b, a, to_float(pa + pb - pc)};
    } else if (kind == 4) {
      // Sharing one vertex.
      t.v0 = r.coin() ? prev.v0 : (r.coin() ? prev.v1 : prev.v2);
      if (is_collinear(t)) t = prev;
    } else if (kind == 5) {
      // Coplanar and overlapping: corners near the earlier triangle's, in its plane.
      glm::vec3 v[3];
      bool exact = true;
      for (glm::vec3& p : v) {
        const double u = r.below(9) / 8.0, w = r.below(9) / 8.0;
        const DVec q = p0 + (p1 - p0) * u + (p2 - p0) * w - (p1 - p0) * 0.25;
        p = to_float(q);
        exact &= to_double(p) == q;
      }
      t = {v[0], v[1], v[2]};
      if (!exact || is_collinear(t)) t = {prev.v1, prev.v2, prev.v0};
    } else if (kind == 6) {
      // A copy: identical, with its vertices rotated (same orientation), or reversed.
      switch (r.below(3)) {
        case 0: t = prev; break;
        case 1: t = {prev.v1, prev.v2, prev.v0}; break;
        default: t = {prev.v0, prev.v2, prev.v1}; break;
      }
    }
    out.push_back(t);
  }
  return out;
}

}  // namespace isect::gen
