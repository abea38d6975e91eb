// Cone distributions (see isect/raygen_cone.h and docs/distributions.md "Cones").
//
// Conventions as in cylinder.cpp: geometry is drawn in double and rounded to float once; only +,
// −, ×, ÷, sqrt, ldexp and nextafter are used; every draw is its own statement. Exact
// constructions (points on the side and the rims, the apex, generator lines, tangent directions)
// are built from small dyadic numbers on axis-aligned cones and kept exact only where every
// component is a float. The shape helpers are the cylinder's (axial_shape.h).
#include "isect/raygen_cone.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "axial_shape.h"
#include "counter_rng.h"
#include "surface_cases.h"

namespace isect::gen {
namespace {

using detail::bad_float;
using detail::corrupt;
using detail::round_float;
using detail::subnormal;
using namespace axial;

// Streams of their own, apart from the other families.
constexpr std::uint64_t kStreamCone = 0x1c0, kStreamRay = 0x100;

// ---------------------------------------------------------------------------------------------
// Cones

Cone dyadic_cone(Rng& r) {
  const double x = (r.below(257) - 128) / 16.0, y = (r.below(257) - 128) / 16.0, z = (r.below(257) - 128) / 16.0;
  const DVec p0(x, y, z);
  const int k = r.below(3);
  const double len = std::ldexp(1.0, r.below(4) - 2);
  DVec p1 = p0;
  p1[k] += r.sign() * len;
  const int e = r.below(4);
  int a = r.below(5), b = r.below(5);
  if (r.one_in(6)) b = a;  // a cylinder
  if (a == 0 && b == 0) a = 1 + r.below(4);
  const bool caps = r.coin();
  return {to_float(p0), round_float(std::ldexp(5.0 * a, -e)), to_float(p1), round_float(std::ldexp(5.0 * b, -e)), caps};
}

Cone oblique_cone(Rng& r) {
  const DVec p0 = detail::uniform3(r, -8, 8);
  const DVec u = random_unit(r);
  const double len = r.octaves(-2, 3);
  double r0 = r.octaves(-3, 3), r1 = r.octaves(-3, 3);
  const int apex = r.below(3);
  if (apex == 0) r0 = 0.0;
  if (apex == 1) r1 = 0.0;
  return {to_float(p0), round_float(r0), to_float(p0 + u * len), round_float(r1), r.coin()};
}

Cone scale_cone(Rng& r) {
  const double size = r.octaves(-20, 20);  // ≈ 1e-6 … 1e6
  // Half-angle slopes |r1 − r0|/len from 2^-12 (a needle, nearly a cylinder) to 2^12 (nearly flat).
  const double slope = r.octaves(-12, 12);
  double len = size, rbig = size * slope;
  if (slope > 1.0) {
    rbig = size;
    len = size / slope;
  }
  DVec axis;
  if (r.coin()) {
    axis = DVec(0.0);
    axis[r.below(3)] = r.sign();
  } else {
    axis = random_unit(r);
  }
  const DVec u = random_unit(r);
  const double offset = r.coin() ? size * r.octaves(0, 24) : r.octaves(10, 20);
  const DVec p0 = u * offset;
  const double small = r.coin() ? 0.0 : rbig * r.unit();
  const bool flip = r.coin();
  return {to_float(p0), round_float(flip ? rbig : small), to_float(p0 + axis * len), round_float(flip ? small : rbig),
          r.coin()};
}

Cone degenerate_cone(Rng& r) {
  Cone c = r.coin() ? dyadic_cone(r) : oblique_cone(r);
  switch (r.below(12)) {
    case 0: c.r0 = c.r1 = 0.0f; break;
    case 1: c.r0 = -0.0f, c.r1 = 0.0f; break;
    case 2: (r.coin() ? c.r0 : c.r1) = -1.0f; break;
    case 3: (r.coin() ? c.r0 : c.r1) = std::fabs(subnormal(r)); break;  // valid
    case 4: c.p1 = c.p0; break;
    case 5: c.p0[r.below(3)] = bad_float(r); break;
    case 6: c.p1[r.below(3)] = bad_float(r); break;
    case 7:
      (r.coin() ? c.r0 : c.r1) = r.coin() ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
      break;
    case 8: {  // valid: an axis one ulp long
      const int k = r.below(3);
      c.p1 = c.p0;
      c.p1[k] = std::nextafter(c.p0[k], kMaxFloat);
      break;
    }
    case 9: c.r1 = c.r0 > 0.0f ? c.r0 : 1.0f, c.r0 = c.r1; break;  // valid: a cylinder
    case 10: (r.coin() ? c.r0 : c.r1) = 0x1p100f; break;             // valid: huge
    default: c.r0 = 0.0f; break;                                     // valid: apex at p0
  }
  return c;
}

Cone cone_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing:
    case Dist::kAxis:
    case Dist::kInside: return r.one_in(4) ? oblique_cone(r) : dyadic_cone(r);
    case Dist::kScale: return scale_cone(r);
    case Dist::kDegenerate: return degenerate_cone(r);
    default: return r.coin() ? dyadic_cone(r) : oblique_cone(r);
  }
}

// ---------------------------------------------------------------------------------------------
// Rays

/// The cone as the ray draws see it: the cylinder's shape with the larger radius, and the radii.
struct ConeShape {
  Shape s;
  double r0 = 1.0, r1 = 0.0;
  double radius(double h) const { return r0 + (r1 - r0) * (h / s.len); }
  DVec apex_or_end() const { return r0 <= r1 ? s.p0 : s.p0 + s.ax * s.len; }
};

ConeShape shape_of(const Cone& c) {
  ConeShape cs;
  const float rmax = std::max(std::fabs(c.r0), std::fabs(c.r1));
  cs.s = axial::shape_of(c.p0, c.p1, std::isfinite(rmax) ? rmax : 1.0f);
  const double r0 = std::fabs(static_cast<double>(c.r0)), r1 = std::fabs(static_cast<double>(c.r1));
  cs.r0 = std::isfinite(r0) ? r0 : 0.0;
  cs.r1 = std::isfinite(r1) ? r1 : 0.0;
  if (cs.r0 == 0.0 && cs.r1 == 0.0) cs.r0 = 1.0;
  return cs;
}

/// A point on the side at axial h = len·j/8 (exact for axis-aligned dyadic cones: the direction
/// (±3·e1 ± 4·e2)/5), else the rounded point; `u` is the unit radial direction used.
DVec side_point(Rng& r, const ConeShape& c, int j, DVec& u) {
  const Shape& s = c.s;
  const double h = s.len * (j / 8.0);
  if (s.aligned) {
    const double a = r.sign() * 3.0, b = r.sign() * 4.0;
    const bool swap = r.coin();
    u = (s.e1 * (swap ? b : a) + s.e2 * (swap ? a : b)) / 5.0;
    const DVec p = s.p0 + s.ax * h + u * c.radius(h);
    if (is_float(p)) return p;
  }
  u = radial(r, s);
  return to_double(to_float(s.p0 + s.ax * h + u * c.radius(h)));
}

/// The generator direction through the side point of radial direction u, from p0 towards p1,
/// scaled by 5·len (small dyadic components for dyadic cones).
DVec generator(const ConeShape& c, const DVec& u) { return (c.s.ax * c.s.len + u * (c.r1 - c.r0)) * 5.0; }

/// A point inside the frustum at axial h, at the fraction rho of the local radius.
DVec inner_point(Rng& r, const ConeShape& c, double h, double rho) {
  return c.s.p0 + c.s.ax * h + radial(r, c.s) * (rho * c.radius(std::clamp(h, 0.0, c.s.len)));
}

Ray uniform_ray(Rng& r, const ConeShape& c) {
  const DVec o = c.s.c + detail::uniform3(r, -3, 3) * c.s.size;
  const DVec d = random_unit(r);
  return make(o, d * std::ldexp(1.0, r.below(5) - 2));
}

Ray targeted_ray(Rng& r, const ConeShape& c) {
  const DVec o = outside(r, c.s);
  const double h = c.s.len * r.uniform(-0.2, 1.2);
  return aim(r, o, inner_point(r, c, h, r.uniform(0.0, 1.3)));
}

Ray grazing_ray(Rng& r, const ConeShape& c) {
  const Shape& s = c.s;
  const int mode = r.below(8);
  if (mode <= 1) {
    // Tangent to the side at a point (a line in the tangent plane, spanned by the circle's tangent
    // and the generator: exact for dyadic cones), or near-tangent by 2^-12 … 2^-40 of the radius.
    DVec u;
    DVec p = side_point(r, c, 1 + r.below(7), u);
    if (mode == 1) p += u * (s.r * r.sign() * std::ldexp(1.0, -12 - r.below(29)));
    DVec t = cross(s.ax, u) * 5.0;
    const double tilt = (r.below(5) - 2) / 4.0;
    const DVec d = t + generator(c, u) * tilt;
    const double back = std::ldexp(1.0, std::ilogb(s.size) + 1 + r.below(2));
    return make(p - d * back, d);
  }
  if (mode == 2) {
    // Through a rim point from outside.
    DVec u;
    const DVec p = side_point(r, c, r.coin() ? 0 : 8, u);
    const DVec o = to_double(to_float(outside(r, s)));
    Ray ray;
    ray.org = to_float(o);
    ray.dir = to_float(p - o);
    return ray;
  }
  if (mode == 3) {
    // Through the apex (or the centre of the smaller end) from outside, or from the axis' far side.
    const DVec o = to_double(to_float(outside(r, s)));
    const DVec a = c.apex_or_end();
    Ray ray;
    ray.org = to_float(o);
    ray.dir = to_float(a - o);
    return ray;
  }
  if (mode == 4) {
    // Along a generator line: on it (the ray runs on the side), or parallel to it, outside or
    // inside by 2^-4 … 2^-30 of the radius (the quadratic is linear: one root).
    DVec u;
    const DVec p = side_point(r, c, r.below(9), u);
    const DVec g = generator(c, u);
    const int where = r.below(3);
    DVec o = p - g * std::ldexp(1.0, std::ilogb(s.size) - 2);
    if (where > 0) o += u * (s.r * (where == 1 ? 1.0 : -1.0) * std::ldexp(1.0, -4 - r.below(27)));
    return make(o, r.coin() ? g : -g);
  }
  if (mode == 5) {
    // In a cap plane (d·â = 0 exactly when axis-aligned).
    const DVec o = s.p0 + s.ax * (r.coin() ? 0.0 : s.len) + s.e1 * (s.r * r.uniform(-2, 2)) - s.e2 * (2.0 * s.r);
    return make(o, s.e2 + s.e1 * ((r.below(5) - 2) / 4.0));
  }
  // Nearly parallel to the axis: tilted by 2^-8 … 2^-40, from before p0, within or near the radius.
  const double tilt = std::ldexp(1.0, -8 - r.below(33));
  const DVec o = inner_point(r, c, -s.len * r.uniform(0.1, 2.0), r.uniform(0.0, 1.2));
  return make(o, s.ax + s.e1 * (r.sign() * tilt));
}

Ray axis_ray(Rng& r, const ConeShape& c) {
  const Shape& s = c.s;
  const int mode = r.below(4);
  if (mode == 3) {
    // Direction components exactly ±0 (both signs).
    DVec d;
    const int first = r.below(3);
    const bool two = r.coin();
    const int second = (first + 1 + r.below(2)) % 3;
    for (int a = 0; a < 3; ++a) d[a] = (a == first || (two && a == second)) ? 0.0 : r.small_int(4);
    const DVec o = s.c + detail::uniform3(r, -1.5, 1.5) * s.size;
    Ray ray = make(o, d);
    for (int a = 0; a < 3; ++a)
      if (d[a] == 0.0) ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    return ray;
  }
  // Parallel to the axis (exactly when axis-aligned): on the axis (through the apex), off it
  // within the radius, or outside the larger radius.
  const double h = s.len * r.uniform(-1.0, 2.0);
  DVec o = s.p0 + s.ax * h;
  if (mode == 1) o = inner_point(r, c, h, r.uniform(0.0, 0.95));
  if (mode == 2) o = s.p0 + s.ax * h + radial(r, s) * (s.r * r.uniform(1.05, 3.0));
  return make(o, s.ax * (r.sign() * std::ldexp(1.0, r.below(5) - 2)));
}

Ray far_ray(Rng& r, const ConeShape& c) {
  const double k = r.octaves(10, 24);  // ≈ 1e3 … 1.7e7 sizes away
  const DVec o = c.s.c + random_unit(r) * (c.s.size * k);
  const DVec target = inner_point(r, c, c.s.len * r.uniform(0.0, 1.0), r.uniform(0.0, 1.3));
  Ray ray = make(o, target - o);
  if (r.coin()) {
    const DVec d = to_double(ray.dir);
    ray.dir = to_float(d / length(d));
  }
  return ray;
}

Ray inside_ray(Rng& r, const ConeShape& c) {
  const Shape& s = c.s;
  const int mode = r.below(4);
  DVec o;
  if (mode == 0) {
    // On the side (exactly for axis-aligned dyadic cones).
    DVec u;
    o = side_point(r, c, r.below(9), u);
  } else if (mode == 1) {
    // On a cap: p0 or p1 plus a small dyadic in-plane offset within the cap's radius.
    const bool top = r.coin();
    const double a = r.below(7) - 3.0, b = r.below(7) - 3.0;
    o = s.p0 + s.ax * (top ? s.len : 0.0) + (s.e1 * a + s.e2 * b) * ((top ? c.r1 : c.r0) / 8.0);
    if (!s.aligned) o = to_double(to_float(o));
  } else if (mode == 2) {
    o = c.apex_or_end();  // the apex itself
  } else {
    o = inner_point(r, c, s.len * r.unit(), r.unit());
  }
  const DVec d = random_unit(r);
  return make(o, d * std::ldexp(1.0, r.below(5) - 2));
}

Ray degenerate_ray(Rng& r, const ConeShape& c) {
  const int mode = r.below(3);
  if (mode == 0) {
    const DVec o = inner_point(r, c, c.s.len * r.uniform(-0.5, 1.5), r.uniform(0.0, 2.0));
    Ray ray = make(o, DVec(0.0));
    for (int a = 0; a < 3; ++a) ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    return ray;
  }
  Ray ray = targeted_ray(r, c);
  if (mode == 1) {
    const int n = 1 + r.below(3);
    const int first = r.below(3);
    for (int k = 0; k < n; ++k) ray.dir[(first + k) % 3] = subnormal(r);
  }
  return ray;
}

Ray draw(Dist dist, Rng& r, const ConeShape& c) {
  switch (dist) {
    case Dist::kUniform: return uniform_ray(r, c);
    case Dist::kTargeted: return targeted_ray(r, c);
    case Dist::kGrazing: return grazing_ray(r, c);
    case Dist::kAxis: return axis_ray(r, c);
    case Dist::kFar: return far_ray(r, c);
    case Dist::kScale: return targeted_ray(r, c);  // the cone carries the scale
    case Dist::kInside: return inside_ray(r, c);
    case Dist::kDegenerate: return degenerate_ray(r, c);
    case Dist::kInvalid: return targeted_ray(r, c);
  }
  return Ray{};
}

/// For one ray in eight: tfar at (or one ulp beside) a side root of the infinite cone in double
/// (the quadratic of cone.fast, scaled so that its leading coefficient is d·d when positive).
void maybe_end_near(Rng& r, Ray& ray, const ConeShape& c) {
  if (!r.one_in(8)) return;
  const Shape& s = c.s;
  const DVec o = to_double(ray.org);
  const DVec d(canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z));
  const DVec f = o - s.p0;
  const double k = (c.r1 - c.r0) / s.len, fa = dot(f, s.ax), da = dot(d, s.ax);
  const DVec fp = f - s.ax * fa, dp = d - s.ax * da;
  const double rf = c.r0 + k * fa, kd = k * da;
  const double a = dot(dp, dp) - kd * kd, b = dot(fp, dp) - rf * kd, cc = dot(fp, fp) - rf * rf;
  if (a > 0.0) detail::end_near_root(r, ray, a, b, cc);
  else detail::end_near_root(r, ray, -a, -b, -cc);
}

}  // namespace

Cone cone_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamCone + static_cast<std::uint64_t>(d), prim_index));
  return cone_of(d, r);
}

Ray cone_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Cone& cone) {
  Rng r(hash(seed, kStreamRay + kStreamCone + static_cast<std::uint64_t>(d), index));
  const ConeShape sh = shape_of(cone);
  Ray ray = draw(d, r, sh);
  if (d == Dist::kInvalid) corrupt(r, ray);
  else maybe_end_near(r, ray, sh);
  return ray;
}

}  // namespace isect::gen
