// General-quadric distributions (see isect/raygen_quadric.h and docs/quadric.md "General-quadric
// distributions").
//
// Conventions as in ellipsoid.cpp: geometry is drawn in double and rounded to float once; every draw
// is its own statement. A shape is Σ αᵢ·xᵢ² + β·x_k + γ in local coordinates x = R·(p − c) (R a
// rotation, the identity for dyadic shapes); rays are drawn from the float quadric itself (surface
// points by solving along random lines in double), so they work for any quadric.
#include "isect/raygen_quadric.h"

#include <algorithm>
#include <cmath>

#include "counter_rng.h"
#include "surface_cases.h"

namespace isect::gen {
namespace {

using detail::bad_float;
using detail::corrupt;
using detail::dot;
using detail::DVec;
using detail::random_unit;
using detail::Rng;
using detail::subnormal;
using detail::to_double;
using detail::to_float;

// A stream of its own, apart from the other families (0x10 … 0xe0 and their rays at 0x100 + …).
constexpr std::uint64_t kStreamQuadric = 0x500, kStreamRay = 0x100;

/// The local form of a shape: Σ alpha[i]·x_i² + beta·x_k + gamma.
struct Local {
  double alpha[3] = {1, 1, 1};
  double beta = 0.0;
  int k = 2;
  double gamma = -1.0;
};

Local local_of(QuadricKind kind, double s) {
  const double s2 = s * s;
  Local l;
  switch (kind) {
    case QuadricKind::kSphere: break;
    case QuadricKind::kEllipsoid: l.alpha[1] = 0.25, l.alpha[2] = 4.0; break;
    case QuadricKind::kCylinder: l.alpha[2] = 0.0; break;
    case QuadricKind::kCone: l.alpha[2] = -1.0, l.gamma = 0.0; break;
    case QuadricKind::kHyperboloid1: l.alpha[2] = -1.0; break;
    case QuadricKind::kHyperboloid2: l.alpha[2] = -1.0, l.gamma = 1.0; break;
    case QuadricKind::kParaboloid: l.alpha[2] = 0.0, l.beta = -1.0, l.gamma = 0.0; break;
    case QuadricKind::kSaddle: l.alpha[1] = -1.0, l.alpha[2] = 0.0, l.beta = -1.0, l.gamma = 0.0; break;
    case QuadricKind::kPlaneCross: l.alpha[1] = -1.0, l.alpha[2] = 0.0, l.gamma = 0.0; break;
    case QuadricKind::kPlanePair: l.alpha[1] = 0.0, l.alpha[2] = 0.0; break;
    case QuadricKind::kCount: break;
  }
  l.gamma *= s2;
  l.beta *= s;
  return l;
}

/// Q(p) = (p − c)ᵀ·Rᵀ·Λ·R·(p − c) + β·R_k·(p − c) + γ in double, rounded once per coefficient;
/// the box is c ± half.
Quadric build(const Local& l, const DVec& c, const DVec (&rot)[3], const DVec& half) {
  double s[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      s[i][j] = 0.0;
      for (int m = 0; m < 3; ++m) s[i][j] += rot[m][i] * l.alpha[m] * rot[m][j];
    }
  DVec g;
  for (int i = 0; i < 3; ++i) g[i] = -2.0 * (s[i][0] * c[0] + s[i][1] * c[1] + s[i][2] * c[2]) + l.beta * rot[l.k][i];
  double j = l.gamma - l.beta * dot(rot[l.k], c);
  for (int i = 0; i < 3; ++i)
    for (int m = 0; m < 3; ++m) j += c[i] * s[i][m] * c[m];
  const double coef[10] = {s[0][0], s[1][1], s[2][2], 2 * s[0][1], 2 * s[0][2], 2 * s[1][2], g[0], g[1], g[2], j};
  Quadric q;
  for (std::size_t i = 0; i < 10; ++i) q.coef[i] = detail::round_float(coef[i]);
  q.lo = to_float(c - half);
  q.hi = to_float(c + half);
  return q;
}

const DVec kIdentity[3] = {DVec(1, 0, 0), DVec(0, 1, 0), DVec(0, 0, 1)};

/// A random rotation (the matrix of a random unit quaternion, rows), in double.
void random_rotation(Rng& r, DVec (&rot)[3]) {
  DVec axis = random_unit(r);
  const double angle = r.uniform(0, 6.283185307179586);
  const double w = std::cos(angle / 2), sn = std::sin(angle / 2);
  const double x = axis.x * sn, y = axis.y * sn, z = axis.z * sn;
  rot[0] = DVec(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y));
  rot[1] = DVec(2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x));
  rot[2] = DVec(2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y));
}

QuadricKind random_kind(Rng& r) { return static_cast<QuadricKind>(r.below(static_cast<int>(QuadricKind::kCount))); }

/// A signed permutation of the local axes (exact), applied to the rows.
void signed_permutation(Rng& r, DVec (&rot)[3]) {
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  const int p = r.below(6);
  for (int i = 0; i < 3; ++i) {
    rot[i] = DVec(0.0);
    rot[i][perms[p][i]] = r.sign();
  }
}

Quadric dyadic(Rng& r) {
  const QuadricKind kind = random_kind(r);
  const DVec c((r.below(257) - 128) / 16.0, (r.below(257) - 128) / 16.0, (r.below(257) - 128) / 16.0);
  const double s = std::ldexp(1.0, r.below(5) - 2);
  Local l = local_of(kind, s);
  // Unequal semi-axes by powers of two (exact), and a random orientation among the world axes.
  if (kind == QuadricKind::kEllipsoid || r.one_in(4))
    for (double& a : l.alpha) a = std::ldexp(a, r.below(5) - 2);
  DVec rot[3];
  signed_permutation(r, rot);
  const double halves[4] = {0.5, 1.0, 1.5, 3.0};
  DVec half;
  for (int i = 0; i < 3; ++i) half[i] = s * halves[r.below(4)];
  return build(l, c, rot, half);
}

Quadric rotated(Rng& r, double s, const DVec& c) {
  const Local l = local_of(random_kind(r), s);
  DVec rot[3];
  random_rotation(r, rot);
  const DVec half = DVec(s * r.uniform(1.0, 3.0), s * r.uniform(1.0, 3.0), s * r.uniform(1.0, 3.0));
  return build(l, c, rot, half);
}

Quadric scale_quadric(Rng& r) {
  // Sizes 2^-20 … 2^20 (≈ 1e-6 … 1e6), the centre 0 … 2^24 sizes from the world origin.
  const double s = r.octaves(-20, 20), offset = r.coin() ? 0.0 : r.octaves(0, 24);
  const DVec c = random_unit(r) * (s * offset);
  if (r.coin()) return rotated(r, s, c);
  const Local l = local_of(random_kind(r), s);
  return build(l, c, kIdentity, DVec(s * 1.5));
}

Quadric degenerate_quadric(Rng& r) {
  Quadric q = r.coin() ? dyadic(r) : rotated(r, r.octaves(-3, 3), detail::uniform3(r, -8, 8));
  const int axis = r.below(3);
  switch (r.below(9)) {
    case 0:
      for (std::size_t i = 0; i < 9; ++i) q.coef[i] = 0.0f;  // a constant: no surface
      break;
    case 1: q.coef[static_cast<std::size_t>(r.below(10))] = bad_float(r); break;
    case 2: q.lo[axis] = bad_float(r); break;
    case 3: std::swap(q.lo[axis], q.hi[axis]); if (q.lo[axis] == q.hi[axis]) q.lo[axis] += 1.0f; break;
    case 4: {
      // A point quadric Σ (xᵢ − cᵢ)² = 0 (valid: the zero-radius sphere, hit only through c).
      const DVec c((r.below(33) - 16) / 4.0, (r.below(33) - 16) / 4.0, (r.below(33) - 16) / 4.0);
      q = build(local_of(QuadricKind::kSphere, 0.0), c, kIdentity, DVec(1.0));
      break;
    }
    case 5: q.hi[axis] = q.lo[axis]; break;  // valid: a flat box
    default: break;                          // an ordinary one, for the degenerate rays
  }
  return q;
}

Quadric quadric_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing:
    case Dist::kAxis:
    case Dist::kInside: return r.one_in(4) ? rotated(r, r.octaves(-3, 3), detail::uniform3(r, -8, 8)) : dyadic(r);
    case Dist::kScale: return scale_quadric(r);
    case Dist::kDegenerate: return degenerate_quadric(r);
    default: return r.coin() ? dyadic(r) : rotated(r, r.octaves(-3, 3), detail::uniform3(r, -8, 8));
  }
}

// ---------------------------------------------------------------------------------------------
// Rays

/// The quadric as the ray draws see it: double coefficients (finite stand-ins for non-finite
/// ones), the box, its centre and size.
struct Shape {
  double k[10] = {1, 1, 1, 0, 0, 0, 0, 0, 0, -1};
  DVec lo{-1.0}, hi{1.0}, m{0.0};
  double size = 1.0;
};

Shape shape_of(const Quadric& q) {
  Shape s;
  for (std::size_t i = 0; i < 10; ++i) s.k[i] = std::isfinite(q.coef[i]) ? static_cast<double>(q.coef[i]) : 0.0;
  for (int a = 0; a < 3; ++a) {
    s.lo[a] = std::isfinite(q.lo[a]) ? static_cast<double>(q.lo[a]) : -1.0;
    s.hi[a] = std::isfinite(q.hi[a]) ? static_cast<double>(q.hi[a]) : 1.0;
    if (s.hi[a] < s.lo[a]) std::swap(s.lo[a], s.hi[a]);
  }
  s.m = (s.lo + s.hi) * 0.5;
  s.size = std::max({s.hi.x - s.lo.x, s.hi.y - s.lo.y, s.hi.z - s.lo.z});
  if (!(s.size > 0.0)) s.size = std::max(1.0, detail::length(s.m) * 1e-3);
  return s;
}

double value(const Shape& s, const DVec& p) {
  const double* k = s.k;
  return p.x * (k[0] * p.x + k[3] * p.y + k[4] * p.z + k[6]) + p.y * (k[1] * p.y + k[5] * p.z + k[7]) +
         p.z * (k[2] * p.z + k[8]) + k[9];
}
DVec gradient(const Shape& s, const DVec& p) {
  const double* k = s.k;
  return {2 * k[0] * p.x + k[3] * p.y + k[4] * p.z + k[6], k[3] * p.x + 2 * k[1] * p.y + k[5] * p.z + k[7],
          k[4] * p.x + k[5] * p.y + 2 * k[2] * p.z + k[8]};
}
double quad_part(const Shape& s, const DVec& v) {
  const double* k = s.k;
  return v.x * (k[0] * v.x + k[3] * v.y + k[4] * v.z) + v.y * (k[1] * v.y + k[5] * v.z) + v.z * k[2] * v.z;
}
bool in_box(const Shape& s, const DVec& p) {
  for (int a = 0; a < 3; ++a)
    if (p[a] < s.lo[a] || p[a] > s.hi[a]) return false;
  return true;
}

/// A point of the surface inside the box, found along random lines through the box (double).
bool surface_point(Rng& r, const Shape& s, DVec& out) {
  for (int tries = 0; tries < 16; ++tries) {
    DVec p;
    for (int a = 0; a < 3; ++a) p[a] = r.uniform(s.lo[a], s.hi[a]);
    const DVec v = random_unit(r);
    const double a = quad_part(s, v), b = dot(gradient(s, p), v), c = value(s, p);
    double t[2];
    int n = 0;
    if (a == 0.0) {
      if (b != 0.0) t[n++] = -c / b;
    } else {
      const double disc = b * b - 4 * a * c;
      if (disc < 0.0) continue;
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      t[n++] = q / a;
      if (q != 0.0) t[n++] = c / q;
    }
    const int first = r.below(2);
    for (int i = 0; i < n; ++i) {
      const DVec x = p + v * t[(first + i) % n];
      if (std::isfinite(x.x) && in_box(s, x)) {
        out = x;
        return true;
      }
    }
  }
  return false;
}

/// For an axis-aligned quadric (D = E = F = 0): a surface point with the other coordinates at the
/// centre of their axes (exact in double for dyadic quadrics; checked: Q = 0 exactly in double),
/// and an axis j along which the line through it is exactly tangent (∂Q/∂x_j = 0, ∂²Q/∂x_j² ≠ 0).
bool exact_surface_point(Rng& r, const Shape& s, DVec& out, int& tangent_axis) {
  const double* k = s.k;
  if (k[3] != 0.0 || k[4] != 0.0 || k[5] != 0.0) return false;
  DVec c = s.m;
  for (int a = 0; a < 3; ++a)
    if (k[a] != 0.0) c[a] = -k[6 + a] / (2 * k[a]);
  const int i = r.below(3);
  if (k[i] == 0.0) return false;
  DVec p = c;
  const double rest = value(s, p);  // Q at the centre line; Q = k_i·(x_i − c_i)² + rest
  const double sq = -rest / k[i];
  if (!(sq >= 0.0)) return false;
  p[i] = c[i] + r.sign() * std::sqrt(sq);
  if (value(s, p) != 0.0 || !in_box(s, p)) return false;
  tangent_axis = -1;
  const int j0 = r.below(3);
  for (int step = 0; step < 3; ++step) {
    const int j = (j0 + step) % 3;
    if (j != i && k[j] != 0.0) tangent_axis = j;
  }
  out = p;
  return true;
}

Ray make(const DVec& o, const DVec& d) {
  Ray ray;
  ray.org = to_float(o);
  ray.dir = to_float(d);
  return ray;
}

DVec box_point(Rng& r, const Shape& s, double widen) {
  DVec p;
  for (int a = 0; a < 3; ++a) p[a] = s.m[a] + (r.uniform(s.lo[a], s.hi[a]) - s.m[a]) * widen;
  return p;
}

DVec target_of(Rng& r, const Shape& s) {
  DVec p;
  if (r.coin() && surface_point(r, s, p)) return p;
  return box_point(r, s, r.coin() ? 1.0 : 1.25);
}

Ray uniform_ray(Rng& r, const Shape& s) {
  return make(s.m + detail::uniform3(r, -3, 3) * s.size, random_unit(r) * r.octaves(-2, 3));
}

Ray targeted_ray(Rng& r, const Shape& s) {
  const DVec target = target_of(r, s);
  const DVec from = s.m + random_unit(r) * (s.size * r.uniform(2, 8));
  return make(from, (target - from) * r.octaves(-2, 3));
}

DVec perpendicular(Rng& r, const DVec& n) {
  for (int tries = 0; tries < 16; ++tries) {
    const DVec p = detail::cross(n, random_unit(r));
    const double l = detail::length(p);
    if (l > 1e-3 * detail::length(n)) return p / l;
  }
  return random_unit(r);
}

Ray grazing_ray(Rng& r, const Shape& s) {
  DVec p, v;
  int j = -1;
  if (r.coin() && exact_surface_point(r, s, p, j) && j >= 0) {
    v = DVec(0.0);
    v[j] = r.sign();  // exactly tangent: a double root at p
  } else if (surface_point(r, s, p)) {
    const DVec n = gradient(s, p);
    v = perpendicular(r, n);
    const double nl = detail::length(n);
    const int kind = r.below(3);
    // Just beside the tangent point along ±∇Q: a near miss or a near-tangent hit.
    if (kind > 0 && nl > 0.0) p = p + n * (s.size * (kind == 1 ? 1.0 : -1.0) * std::ldexp(1.0, -10 - r.below(40)) / nl);
  } else {
    return targeted_ray(r, s);
  }
  const DVec d = v * r.octaves(-1, 2);
  if (r.one_in(4)) return make(p, d);  // starting at the tangent point
  return make(p - v * (s.size * r.uniform(1, 4)), d);
}

Ray axis_ray(Rng& r, const Shape& s) {
  const int i = r.below(3);
  if (r.coin()) {
    // Through a box corner or a face centre, from outside, with a small-integer direction (exact).
    DVec aim;
    for (int a = 0; a < 3; ++a) aim[a] = r.coin() ? s.lo[a] : s.hi[a];
    if (r.coin()) aim[i] = s.m[i];
    DVec d(r.below(7) - 3, r.below(7) - 3, r.below(7) - 3);
    if (d == DVec(0.0)) d[i] = 1.0;
    const double back = std::ldexp(s.size, 1 + r.below(2));
    return make(aim - d * back, d);
  }
  // Along a world axis (components exactly ±0), e.g. along a paraboloid's axis (a = 0: linear).
  DVec d(0.0);
  d[i] = r.sign();
  DVec o = box_point(r, s, 1.2);
  if (r.coin()) o = s.m;
  o[i] = s.m[i] - d[i] * s.size * r.uniform(2, 4);
  return make(o, d);
}

Ray far_ray(Rng& r, const Shape& s) {
  const DVec target = target_of(r, s);
  const double dist = r.octaves(10, 24) * s.size;
  const DVec o = s.m + random_unit(r) * dist;
  return make(o, (target - o) * (1.0 / dist) * r.octaves(-2, 3));
}

Ray inside_ray(Rng& r, const Shape& s) {
  DVec p;
  int j = -1;
  switch (r.below(3)) {
    case 0:
      if (exact_surface_point(r, s, p, j)) break;  // exactly on the surface for dyadic quadrics
      [[fallthrough]];
    case 1:
      if (surface_point(r, s, p)) break;  // on the surface up to rounding
      [[fallthrough]];
    default: p = box_point(r, s, 1.0); break;  // inside the box
  }
  return make(p, random_unit(r) * r.octaves(-1, 2));
}

Ray degenerate_ray(Rng& r, const Shape& s) {
  Ray ray = targeted_ray(r, s);
  switch (r.below(3)) {
    case 0: ray.dir = glm::vec3(0.0f); break;
    case 1: {
      const int n = 1 + r.below(3);
      const int first = r.below(3);
      ray.dir = glm::vec3(0.0f);
      for (int k = 0; k < n; ++k) ray.dir[(first + k) % 3] = subnormal(r);
      break;
    }
    default: break;  // a targeted ray: the quadric is the degenerate part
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
    case Dist::kScale: return r.coin() ? targeted_ray(r, s) : far_ray(r, s);
    case Dist::kInside: return inside_ray(r, s);
    case Dist::kDegenerate: return degenerate_ray(r, s);
    case Dist::kInvalid: return targeted_ray(r, s);
  }
  return Ray{};
}

/// For one ray in eight: tfar at (or one ulp beside) a root in double (end_near_root's a, b/2, c).
void maybe_end_near(Rng& r, Ray& ray, const Shape& s) {
  if (!r.one_in(8)) return;
  const DVec o = to_double(ray.org);
  const DVec d(canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z));
  double a = quad_part(s, d), b = dot(gradient(s, o), d) * 0.5, c = value(s, o);
  if (a < 0.0) a = -a, b = -b, c = -c;  // end_near_root reads a > 0 as "has a quadratic"
  detail::end_near_root(r, ray, a, b, c);
}

}  // namespace

const char* quadric_kind_name(QuadricKind k) {
  constexpr const char* kNames[] = {"sphere",       "ellipsoid",  "cylinder", "cone",        "hyperboloid1",
                                    "hyperboloid2", "paraboloid", "saddle",   "plane_cross", "plane_pair"};
  const int i = static_cast<int>(k);
  return i >= 0 && i < static_cast<int>(QuadricKind::kCount) ? kNames[i] : "?";
}

Quadric dyadic_quadric(QuadricKind k, const glm::vec3& c, int e, float box_half) {
  const double s = std::ldexp(1.0, e);
  return build(local_of(k, s), to_double(c), kIdentity, DVec(static_cast<double>(box_half) * s));
}

Quadric quadric_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamQuadric + static_cast<std::uint64_t>(d), prim_index));
  return quadric_of(d, r);
}

Ray quadric_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Quadric& q) {
  Rng r(hash(seed, kStreamRay + kStreamQuadric + static_cast<std::uint64_t>(d), index));
  const Shape sh = shape_of(q);
  Ray ray = draw(d, r, sh);
  if (d == Dist::kInvalid) corrupt(r, ray);
  else maybe_end_near(r, ray, sh);
  return ray;
}

}  // namespace isect::gen
