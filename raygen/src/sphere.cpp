// Sphere distributions (see isect/raygen_sphere.h and docs/quadric.md "Sphere distributions").
//
// Conventions as in raygen.cpp and triangle.cpp: geometry is drawn in double and rounded to float
// once; only +, −, ×, ÷, sqrt, ldexp, ilogb and nextafter are used; every draw is its own statement
// (argument evaluation order is unspecified). Exact constructions (surface points, tangent rays)
// are built in double from small dyadic numbers and kept only if every component is a float
// exactly; otherwise the rounded construction is used, which then is near, not on, the surface.
#include "isect/raygen_sphere.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "counter_rng.h"
#include "surface_cases.h"

namespace isect::gen {
namespace {

using detail::cross;
using detail::DVec;
using detail::dot;
using detail::length;
using detail::random_unit;
using detail::bad_float;
using detail::corrupt;
using detail::Rng;
using detail::subnormal;
using detail::to_double;
using detail::to_float;

// A stream of its own, apart from the box (0x10 … 0x30) and triangle (0x40, 0x50) families.
constexpr std::uint64_t kStreamSphere = 0x60, kStreamRay = 0x100;

/// Integer vectors of integer length n: the points c + u·2^e of a sphere of radius n·2^e.
struct Quadruple {
  int x, y, z, n;
};
constexpr Quadruple kQuadruples[] = {{1, 0, 0, 1}, {1, 2, 2, 3},  {0, 3, 4, 5},  {2, 3, 6, 7},   {1, 4, 8, 9},
                                     {4, 4, 7, 9}, {2, 6, 9, 11}, {3, 4, 12, 13}, {2, 10, 11, 15}};
constexpr int kNumQuadruples = static_cast<int>(sizeof kQuadruples / sizeof kQuadruples[0]);

// ---------------------------------------------------------------------------------------------
// Spheres

Sphere make_sphere(const DVec& c, double r) { return {to_float(c), detail::round_float(r)}; }

DVec dyadic_center(Rng& r) {
  const double x = (r.below(257) - 128) / 16.0, y = (r.below(257) - 128) / 16.0, z = (r.below(257) - 128) / 16.0;
  return {x, y, z};
}

Sphere dyadic_sphere(Rng& r) {
  const DVec c = dyadic_center(r);
  const int q = r.below(kNumQuadruples);
  const int k = r.below(4);
  return make_sphere(c, std::ldexp(static_cast<double>(kQuadruples[q].n), -k));
}

Sphere general_sphere(Rng& r) {
  const DVec c = detail::uniform3(r, -8, 8);
  return make_sphere(c, r.octaves(-3, 3));
}

Sphere scale_sphere(Rng& r) {
  if (r.coin()) {
    // Radii 2^-20 … 2^20 (≈ 1e-6 … 1e6), the centre 1 … 2^24 radii from the world origin.
    const double radius = r.octaves(-20, 20), offset = r.octaves(0, 24);
    const DVec u = random_unit(r);
    return make_sphere(u * (radius * offset), radius);
  }
  // Sizes and offsets 2^-100 … 2^100 (≈ 1e-30 … 1e30) independently.
  const double radius = r.octaves(-100, 100), offset = r.octaves(-100, 100);
  const DVec u = random_unit(r);
  return make_sphere(u * offset, radius);
}

Sphere degenerate_sphere(Rng& r) {
  Sphere s = r.coin() ? dyadic_sphere(r) : general_sphere(r);
  switch (r.below(8)) {
    case 0: s.radius = 0.0f; break;
    case 1: s.radius = -0.0f; break;
    case 2: s.radius = -s.radius; break;
    case 3: s.radius = std::fabs(subnormal(r)); break;  // valid, but a^2-sized terms underflow in float
    case 4: s.center[r.below(3)] = bad_float(r); break;
    case 5: s.radius = r.coin() ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity(); break;
    case 6: s.radius = 0x1p120f; break;  // valid: r² overflows in float, the rays stay finite
    default: break;                       // an ordinary sphere, for the degenerate rays
  }
  return s;
}

Sphere sphere_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing:
    case Dist::kAxis: return dyadic_sphere(r);
    case Dist::kScale: return scale_sphere(r);
    case Dist::kDegenerate: return degenerate_sphere(r);
    default: return r.coin() ? dyadic_sphere(r) : general_sphere(r);
  }
}

// ---------------------------------------------------------------------------------------------
// Rays

/// The sphere as the ray draws see it: finite stand-ins for non-finite or non-positive values.
struct Shape {
  DVec c{0.0};
  double r = 1.0;
  int quadruple = -1;  ///< index into kQuadruples with n·2^e == r (exact surface points), else −1
  int e = 0;
};

Shape shape_of(const Sphere& s) {
  Shape sh;
  for (int a = 0; a < 3; ++a) sh.c[a] = std::isfinite(s.center[a]) ? static_cast<double>(s.center[a]) : 0.0;
  const double r = std::fabs(static_cast<double>(s.radius));
  sh.r = std::isfinite(r) && r > 0.0 ? r : 1.0;
  // The odd part of the radius: r = m·2^e.
  int e = std::ilogb(sh.r) - 52;
  double m = std::ldexp(sh.r, -e);
  while (m * 0.5 == std::trunc(m * 0.5)) {
    m *= 0.5;
    ++e;
  }
  for (int q = 0; q < kNumQuadruples; ++q)
    if (kQuadruples[q].n == m) {
      sh.quadruple = q;
      sh.e = e;
      break;
    }
  return sh;
}

Ray make(const DVec& o, const DVec& d) {
  Ray ray;
  ray.org = to_float(o);
  ray.dir = to_float(d);
  return ray;
}

bool is_float(const DVec& v) { return to_double(to_float(v)) == v; }

/// A randomly signed and rotated copy of the quadruple's vector (exact small integers).
DVec quadruple_vector(Rng& r, int q) {
  const int v[3] = {kQuadruples[q].x, kQuadruples[q].y, kQuadruples[q].z};
  const int rot = r.below(3);
  DVec u;
  for (int a = 0; a < 3; ++a) {
    const double sign = r.sign();
    u[(a + rot) % 3] = sign * v[a];
  }
  return u;
}

/// A point exactly on the surface if the sphere allows one (p = c + u·2^e, u integer of length
/// n), else the rounded c + r·(random unit): then within about an ulp of the surface.
/// `normal` receives the direction from the centre (u, not normalized, or the unit vector).
DVec surface_point(Rng& r, const Shape& s, DVec& normal, bool& exact) {
  if (s.quadruple >= 0) {
    const DVec u = quadruple_vector(r, s.quadruple);
    const DVec p = s.c + u * std::ldexp(1.0, s.e);
    if (is_float(p)) {
      normal = u;
      exact = true;
      return p;
    }
  }
  const DVec u = random_unit(r);
  normal = u;
  exact = false;
  return to_double(to_float(s.c + u * s.r));
}

/// A small-integer vector perpendicular to n (exactly, for integer n): n × w.
DVec perpendicular(Rng& r, const DVec& n) {
  for (int tries = 0; tries < 16; ++tries) {
    const double x = r.below(7) - 3.0, y = r.below(7) - 3.0, z = r.below(7) - 3.0;
    const DVec d = cross(n, DVec(x, y, z));
    if (dot(d, d) > 0.0) return d;
  }
  return std::fabs(n.x) < std::fabs(n.z) ? DVec(0, -n.z, n.y) : DVec(-n.y, n.x, 0);
}

/// Origin target − k·d for the largest of k, k/2, … (24 tries) that is a float exactly; dir = d.
/// With d and target floats, org + k'·dir = target exactly. Returns false (origin rounded) otherwise.
bool through(const DVec& target, const DVec& d, double k, Ray& ray) {
  ray.dir = to_float(d);
  const DVec df = to_double(ray.dir);
  for (int m = 0; m < 24; ++m, k *= 0.5) {
    const DVec o = target - df * k;
    if (is_float(o) && df == d) {
      ray.org = to_float(o);
      return true;
    }
  }
  ray.org = to_float(target - df * k);
  return false;
}

/// A parameter of the order of a few radii for a direction d: 2^j with |k·d| ≈ 1 … 8 r.
double aim_k(Rng& r, const Shape& s, const DVec& d) {
  const double l = length(d);
  const double k = std::ldexp(1.0, std::ilogb(s.r / l) + r.below(4));
  return k;
}

/// A unit vector perpendicular to v.
DVec orthogonal_unit(Rng& r, const DVec& v) {
  const double lv = length(v);
  const DVec u = lv > 0.0 ? v / lv : DVec(0, 0, 1);
  for (int tries = 0; tries < 64; ++tries) {
    DVec w = random_unit(r);
    w -= u * dot(w, u);
    const double l = length(w);
    if (l > 1e-3) return w / l;
  }
  return std::fabs(u.x) < 0.5 ? DVec(0, -u.z, u.y) / std::sqrt(u.y * u.y + u.z * u.z)
                              : DVec(-u.z, 0, u.x) / std::sqrt(u.x * u.x + u.z * u.z);
}

/// From o, towards a point ρ·r beside the centre perpendicular to the view (ρ uniform in [0, 2):
/// about half hit); d = target − o times 2^-4 … 2^4.
Ray aimed_beside(Rng& r, const Shape& s, const DVec& o) {
  const DVec w = orthogonal_unit(r, s.c - o);
  const double rho = r.uniform(0.0, 2.0);
  const DVec target = s.c + w * (rho * s.r);
  Ray ray = make(o, target - o);
  const int k = r.below(9) - 4;
  for (int a = 0; a < 3; ++a) ray.dir[a] = std::ldexp(ray.dir[a], k);
  return ray;
}

Ray uniform_ray(Rng& r, const Shape& s) {
  const DVec o = s.c + detail::uniform3(r, -3, 3) * s.r;
  const DVec d = random_unit(r);
  return make(o, d * std::ldexp(1.0, r.below(5) - 2));
}

Ray targeted_ray(Rng& r, const Shape& s) {
  const DVec u = random_unit(r);
  const DVec o = s.c + u * (s.r * r.uniform(1.5, 4.5));
  return aimed_beside(r, s, o);
}

Ray grazing_ray(Rng& r, const Shape& s) {
  Ray ray;
  const int mode = r.below(6);
  DVec n;
  bool exact = false;
  const DVec p = surface_point(r, s, n, exact);
  if (mode <= 3) {
    // Through a surface point perpendicular to its normal: tangent (exactly for an exact point and
    // an integer normal); modes 2 and 3 then move the origin 1 … 4 ulps along one axis.
    DVec d;
    if (exact) {
      d = perpendicular(r, n);
    } else {
      d = orthogonal_unit(r, n);
      d *= std::ldexp(1.0, r.below(5) - 2);
    }
    through(p, d, aim_k(r, s, d), ray);
    if (mode >= 2) {
      const int a = r.below(3);
      const int ulps = 1 + r.below(4);
      const float towards = r.coin() ? kMaxFloat : -kMaxFloat;
      for (int k = 0; k < ulps; ++k) ray.org[a] = std::nextafter(ray.org[a], towards);
    }
    return ray;
  }
  // The line at distance r·(1 ± 2^-k), k = 12 … 40, from the centre (rounded): barely in or out.
  const DVec nu = n / length(n);
  const DVec w = orthogonal_unit(r, nu);
  const double sign = r.sign();
  const DVec q = s.c + nu * (s.r * (1.0 + sign * std::ldexp(1.0, -12 - r.below(29))));
  const double k = r.uniform(1.0, 8.0);
  return make(q - w * (s.r * k), w);
}

Ray axis_ray(Rng& r, const Shape& s) {
  bool zero[3] = {false, false, false};
  const int first = r.below(3);
  zero[first] = true;
  const bool two = r.coin();
  if (two) zero[(first + 1 + r.below(2)) % 3] = true;
  DVec d;
  for (int a = 0; a < 3; ++a) d[a] = zero[a] ? 0.0 : r.small_int(4);
  // The target: the centre, an axis point c ± r·e_b of a zero axis b (the ray runs in the plane
  // tangent there when one component is zero, along the tangent line when two are), or a point
  // beside the centre.
  DVec target = s.c;
  const int kind = r.below(3);
  if (kind == 1) {
    const double sign = r.sign();
    target[first] += sign * s.r;
  } else if (kind == 2) {
    DVec off = detail::uniform3(r, -1, 1) * s.r;
    for (int a = 0; a < 3; ++a)
      if (!zero[a]) off[a] = 0.0;
    target += off;
  }
  Ray ray;
  through(target, d, aim_k(r, s, d), ray);
  for (int a = 0; a < 3; ++a)
    if (zero[a]) ray.dir[a] = r.coin() ? 0.0f : -0.0f;
  return ray;
}

Ray far_ray(Rng& r, const Shape& s) {
  const DVec u = random_unit(r);
  const DVec o = s.c + u * (s.r * r.octaves(10, 24));  // ≈ 1e3 … 1.7e7 radii
  if (r.one_in(4)) {
    const DVec d = s.c - o;  // at the centre
    return make(o, r.coin() ? d / length(d) : d);
  }
  Ray ray = aimed_beside(r, s, o);
  if (r.coin()) {
    const DVec d = to_double(ray.dir);
    ray.dir = to_float(d / length(d));
  }
  return ray;
}

Ray inside_ray(Rng& r, const Shape& s) {
  DVec o;
  switch (r.below(8)) {
    case 0: o = s.c; break;  // the centre
    case 1:
    case 2: {  // exactly on the surface where possible, else rounded (a hit point's rounding)
      DVec n;
      bool exact = false;
      o = surface_point(r, s, n, exact);
      break;
    }
    case 3: {  // rounded surface point pulled in by 2^-24 … 2^-20 of the radius: just inside
      const DVec u = random_unit(r);
      o = s.c + u * (s.r * (1.0 - std::ldexp(1.0, -20 - r.below(5))));
      break;
    }
    default: {
      const DVec u = random_unit(r);
      o = s.c + u * (s.r * r.unit());
      break;
    }
  }
  const DVec d = random_unit(r);
  return make(o, d * std::ldexp(1.0, r.below(5) - 2));
}

Ray degenerate_ray(Rng& r, const Shape& s) {
  const int mode = r.below(4);
  if (mode == 0) {
    // Zero direction: a point query, often exactly on the surface.
    DVec n;
    bool exact = false;
    DVec o;
    if (r.coin()) {
      o = surface_point(r, s, n, exact);
    } else {
      const DVec u = random_unit(r);
      o = s.c + u * (s.r * r.uniform(0.0, 2.0));
    }
    Ray ray = make(o, DVec(0.0));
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
    case Dist::kScale: return targeted_ray(r, s);  // the sphere carries the scale
    case Dist::kInside: return inside_ray(r, s);
    case Dist::kDegenerate: return degenerate_ray(r, s);
    case Dist::kInvalid: return targeted_ray(r, s);
  }
  return Ray{};
}

/// For one ray in eight: tfar at (or one ulp beside) a root in double — the first one at or after
/// 0, else the closest approach — and for a quarter of those tnear = tfar as well.
void maybe_end_near(Rng& r, Ray& ray, const Shape& s) {
  if (!r.one_in(8)) return;
  const DVec o = to_double(ray.org);
  const DVec d(canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z));
  const DVec f = o - s.c;
  const double a = dot(d, d), b = dot(f, d), c = dot(f, f) - s.r * s.r;
  detail::end_near_root(r, ray, a, b, c);
}

}  // namespace

Sphere sphere_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamSphere + static_cast<std::uint64_t>(d), prim_index));
  return sphere_of(d, r);
}

Ray sphere_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Sphere& s) {
  Rng r(hash(seed, kStreamRay + kStreamSphere + static_cast<std::uint64_t>(d), index));
  const Shape sh = shape_of(s);
  Ray ray = draw(d, r, sh);
  if (d == Dist::kInvalid) corrupt(r, ray);
  else maybe_end_near(r, ray, sh);
  return ray;
}

}  // namespace isect::gen
