// Disk and plane distributions (see isect/raygen_planar.h and docs/quadric.md "Disk and plane
// distributions").
//
// Conventions as in sphere.cpp: geometry is drawn in double and rounded to float once; only +, −,
// ×, ÷, sqrt, ldexp, ilogb and nextafter are used; every draw is its own statement. Exact
// constructions (rim points, surface points, in-plane directions) are built from small dyadic
// numbers and kept only if every component is a float exactly.
#include "isect/raygen_planar.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "counter_rng.h"
#include "surface_cases.h"

namespace isect::gen {
namespace {

using detail::bad_float;
using detail::corrupt;
using detail::cross;
using detail::DVec;
using detail::dot;
using detail::length;
using detail::random_unit;
using detail::Rng;
using detail::subnormal;
using detail::to_double;
using detail::to_float;

// Streams of their own, apart from the box (0x10 … 0x30), triangle (0x40, 0x50) and sphere (0x60)
// families.
constexpr std::uint64_t kStreamDisk = 0x70, kStreamPlane = 0x80, kStreamRay = 0x100;

bool is_float(const DVec& v) { return to_double(to_float(v)) == v; }

DVec dyadic_point(Rng& r) {
  const double x = (r.below(257) - 128) / 16.0, y = (r.below(257) - 128) / 16.0, z = (r.below(257) - 128) / 16.0;
  return {x, y, z};
}

/// An axis-aligned normal (±e_k times a power of two) or a small-integer one.
DVec dyadic_normal(Rng& r) {
  DVec n(0.0);
  if (r.coin()) {
    const int k = r.below(3);
    const double sign = r.sign();
    n[k] = sign * std::ldexp(1.0, r.below(5) - 2);
    return n;
  }
  for (int tries = 0; tries < 16 && dot(n, n) == 0.0; ++tries) {
    const double x = r.below(7) - 3.0, y = r.below(7) - 3.0, z = r.below(7) - 3.0;
    n = DVec(x, y, z);
  }
  return dot(n, n) > 0.0 ? n : DVec(0, 0, 1);
}

// ---------------------------------------------------------------------------------------------
// Disks

Disk dyadic_disk(Rng& r) {
  const DVec c = dyadic_point(r);
  const DVec n = dyadic_normal(r);
  const int k = r.below(4);
  return {to_float(c), to_float(n), detail::round_float(std::ldexp(5.0, -k))};
}

Disk general_disk(Rng& r) {
  const DVec c = detail::uniform3(r, -8, 8);
  const DVec n = random_unit(r);
  const double radius = r.octaves(-3, 3);
  return {to_float(c), to_float(n), detail::round_float(radius)};
}

Disk scale_disk(Rng& r) {
  const DVec n = random_unit(r);
  if (r.coin()) {
    const double radius = r.octaves(-20, 20), offset = r.octaves(0, 24);
    const DVec u = random_unit(r);
    return {to_float(u * (radius * offset)), to_float(n), detail::round_float(radius)};
  }
  const double radius = r.octaves(-100, 100), offset = r.octaves(-100, 100);
  const DVec u = random_unit(r);
  const double nscale = r.octaves(-60, 60);
  return {to_float(u * offset), to_float(n * nscale), detail::round_float(radius)};
}

Disk degenerate_disk(Rng& r) {
  Disk d = r.coin() ? dyadic_disk(r) : general_disk(r);
  switch (r.below(9)) {
    case 0: d.radius = 0.0f; break;
    case 1: d.radius = -0.0f; break;
    case 2: d.radius = -d.radius; break;
    case 3: d.radius = std::fabs(subnormal(r)); break;  // valid: r² underflows in float
    case 4: d.center[r.below(3)] = bad_float(r); break;
    case 5: d.normal = glm::vec3(r.coin() ? 0.0f : -0.0f, 0.0f, r.coin() ? 0.0f : -0.0f); break;
    case 6: {  // valid: a normal of subnormal components (its products underflow in float)
      for (int a = 0; a < 3; ++a) d.normal[a] = subnormal(r);
      break;
    }
    case 7: d.radius = r.coin() ? 0x1p120f : std::numeric_limits<float>::infinity(); break;
    default: d.normal[r.below(3)] = bad_float(r); break;
  }
  return d;
}

Disk disk_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing:
    case Dist::kAxis:
    case Dist::kInside: return dyadic_disk(r);
    case Dist::kScale: return scale_disk(r);
    case Dist::kDegenerate: return degenerate_disk(r);
    default: return r.coin() ? dyadic_disk(r) : general_disk(r);
  }
}

// ---------------------------------------------------------------------------------------------
// Planes

Plane dyadic_plane(Rng& r) {
  const DVec n = dyadic_normal(r);
  const double offset = (r.below(257) - 128) / 16.0;
  return {to_float(n), detail::round_float(offset)};
}

Plane general_plane(Rng& r) {
  const DVec n = random_unit(r);
  const double offset = r.uniform(-8, 8);
  return {to_float(n), detail::round_float(offset)};
}

Plane scale_plane(Rng& r) {
  const DVec n = random_unit(r);
  const double nscale = r.octaves(-60, 60), offset = r.octaves(-100, 100);
  const double sign = r.sign();
  return {to_float(n * nscale), detail::round_float(sign * offset * nscale)};
}

Plane degenerate_plane(Rng& r) {
  Plane p = r.coin() ? dyadic_plane(r) : general_plane(r);
  switch (r.below(6)) {
    case 0: p.normal = glm::vec3(0.0f, r.coin() ? 0.0f : -0.0f, 0.0f); break;
    case 1: p.normal[r.below(3)] = bad_float(r); break;
    case 2: p.offset = bad_float(r); break;
    case 3: {
      for (int a = 0; a < 3; ++a) p.normal[a] = subnormal(r);
      break;
    }
    case 4: p.offset = 0x1p120f; break;  // valid: the plane is far from every ray's origin
    default: break;                      // an ordinary plane, for the degenerate rays
  }
  return p;
}

Plane plane_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing:
    case Dist::kAxis:
    case Dist::kInside: return dyadic_plane(r);
    case Dist::kScale: return scale_plane(r);
    case Dist::kDegenerate: return degenerate_plane(r);
    default: return r.coin() ? dyadic_plane(r) : general_plane(r);
  }
}

// ---------------------------------------------------------------------------------------------
// Rays

/// The surface as the ray draws see it: a centre c in the plane, the normal n (as given, finite
/// stand-ins for bad values), the unit normal, the size r and an in-plane frame (e1, e2). For an
/// axis-aligned normal the frame is the other two axes, exactly.
struct Shape {
  DVec c{0.0}, n{0, 0, 1}, un{0, 0, 1}, e1{1, 0, 0}, e2{0, 1, 0};
  double r = 1.0;
  bool axis_aligned = false;  ///< for a plane, r is only the scale of the draws
};

void complete(Shape& s) {
  const double l = length(s.n);
  s.un = l > 0.0 && std::isfinite(l) ? s.n / l : DVec(0, 0, 1);
  int zeros = 0, axis = 2;
  for (int a = 0; a < 3; ++a) {
    if (s.un[a] == 0.0) ++zeros;
    else axis = a;
  }
  s.axis_aligned = zeros == 2;
  if (s.axis_aligned) {
    s.e1 = DVec(0.0);
    s.e2 = DVec(0.0);
    s.e1[(axis + 1) % 3] = 1.0;
    s.e2[(axis + 2) % 3] = 1.0;
    return;
  }
  const DVec helper = std::fabs(s.un.x) < 0.5 ? DVec(1, 0, 0) : DVec(0, 1, 0);
  s.e1 = cross(s.un, helper);
  s.e1 /= length(s.e1);
  s.e2 = cross(s.un, s.e1);
}

Shape shape_of(const Disk& d) {
  Shape sh;
  for (int a = 0; a < 3; ++a) {
    sh.c[a] = std::isfinite(d.center[a]) ? static_cast<double>(d.center[a]) : 0.0;
    sh.n[a] = std::isfinite(d.normal[a]) ? static_cast<double>(d.normal[a]) : 0.0;
  }
  if (dot(sh.n, sh.n) == 0.0) sh.n = DVec(0, 0, 1);
  const double r = std::fabs(static_cast<double>(d.radius));
  sh.r = std::isfinite(r) && r > 0.0 ? r : 1.0;
  complete(sh);
  return sh;
}

Shape shape_of(const Plane& p) {
  Shape sh;
  for (int a = 0; a < 3; ++a) sh.n[a] = std::isfinite(p.normal[a]) ? static_cast<double>(p.normal[a]) : 0.0;
  if (dot(sh.n, sh.n) == 0.0) sh.n = DVec(0, 0, 1);
  const double offset = std::isfinite(p.offset) ? static_cast<double>(p.offset) : 0.0;
  sh.c = sh.n * (offset / dot(sh.n, sh.n));  // the closest point to the world origin (rounded)
  const double l = length(sh.c);
  sh.r = l >= 1.0 ? l : 1.0;
  complete(sh);
  return sh;
}

Ray make(const DVec& o, const DVec& d) {
  Ray ray;
  ray.org = to_float(o);
  ray.dir = to_float(d);
  return ray;
}

/// A point in the plane at ρ·r from the centre along a random in-plane direction.
DVec plane_point(Rng& r, const Shape& s, double rho) {
  DVec w = random_unit(r);
  w -= s.un * dot(w, s.un);
  const double l = length(w);
  w = l > 1e-6 ? w / l : s.e1;
  return s.c + w * (rho * s.r);
}

/// From o towards `target`; the direction scaled by 2^-4 … 2^4.
Ray aim(Rng& r, const DVec& o, const DVec& target) {
  Ray ray = make(o, target - o);
  const int k = r.below(9) - 4;
  for (int a = 0; a < 3; ++a) ray.dir[a] = std::ldexp(ray.dir[a], k);
  return ray;
}

/// An origin at distance k·r from the plane on a random side, offset sideways.
DVec off_plane(Rng& r, const Shape& s, double k) {
  const double side = r.sign();
  const DVec lateral = detail::uniform3(r, -2, 2) * s.r;
  DVec o = s.c + lateral - s.un * dot(lateral, s.un);
  return o + s.un * (side * k * s.r);
}

Ray uniform_ray(Rng& r, const Shape& s) {
  const DVec o = s.c + detail::uniform3(r, -3, 3) * s.r;
  const DVec d = random_unit(r);
  return make(o, d * std::ldexp(1.0, r.below(5) - 2));
}

Ray targeted_ray(Rng& r, const Shape& s) {
  const double k = r.uniform(0.5, 4.0);
  const DVec o = off_plane(r, s, k);
  const double rho = r.uniform(0.0, 2.0);
  return aim(r, o, plane_point(r, s, rho));
}

/// A point exactly on the rim (axis-aligned dyadic disks: c + (±3, ±4)·r/5 in the plane), else
/// c + r·(1 ± 2^-k)·w rounded: barely in or out.
DVec rim_point(Rng& r, const Shape& s, bool& exact) {
  exact = false;
  if (s.axis_aligned) {
    const double a = r.sign() * 3.0, b = r.sign() * 4.0;
    const bool swap = r.coin();
    const DVec p = s.c + (s.e1 * (swap ? b : a) + s.e2 * (swap ? a : b)) * (s.r / 5.0);
    if (is_float(p)) {
      exact = true;
      return p;
    }
  }
  const double sign = r.sign();
  const double rho = 1.0 + sign * std::ldexp(1.0, -12 - r.below(29));
  return to_double(to_float(plane_point(r, s, rho)));
}

Ray grazing_ray(Rng& r, const Shape& s) {
  const int mode = r.below(6);
  if (mode <= 2) {
    // Through a rim point (exactly where possible) from above or below; mode 2 nudges the origin.
    bool exact = false;
    const DVec p = rim_point(r, s, exact);
    const DVec o = off_plane(r, s, r.uniform(0.5, 3.0));
    Ray ray;
    const DVec d = p - to_double(to_float(o));
    ray.org = to_float(o);
    ray.dir = to_float(d);
    if (mode == 2) {
      const int a = r.below(3);
      const float towards = r.coin() ? kMaxFloat : -kMaxFloat;
      ray.org[a] = std::nextafter(ray.org[a], towards);
    }
    return ray;
  }
  if (mode == 3) {
    // Inside the plane (n·d = 0 exactly for an axis-aligned normal): a miss by definition.
    const DVec o = s.c + s.e1 * (s.r * r.uniform(-2, 2));
    return make(o, s.axis_aligned ? s.e2 : cross(s.n, DVec(1, 2, 3)));
  }
  // Nearly parallel: an in-plane direction tilted by 2^-k, k = 8 … 40.
  const DVec o = off_plane(r, s, std::ldexp(1.0, -r.below(8)));
  const double tilt = std::ldexp(1.0, -8 - r.below(33));
  const double side = r.sign();
  return make(o, s.e1 + s.un * (side * tilt));
}

Ray axis_ray(Rng& r, const Shape& s) {
  // Direction components exactly ±0; the origin often exactly in the plane (dyadic shapes).
  DVec d;
  const int first = r.below(3);
  const bool two = r.coin();
  const int second = (first + 1 + r.below(2)) % 3;
  for (int a = 0; a < 3; ++a) d[a] = (a == first || (two && a == second)) ? 0.0 : r.small_int(4);
  DVec o = s.c + detail::uniform3(r, -1.5, 1.5) * s.r;
  if (r.coin() && s.axis_aligned) o -= s.un * dot(o - s.c, s.un);  // exactly in the plane
  Ray ray = make(o, d);
  for (int a = 0; a < 3; ++a)
    if (d[a] == 0.0) ray.dir[a] = r.coin() ? 0.0f : -0.0f;
  return ray;
}

Ray far_ray(Rng& r, const Shape& s) {
  const double k = r.octaves(10, 24);  // ≈ 1e3 … 1.7e7 sizes away
  const DVec u = random_unit(r);
  const DVec o = s.c + u * (s.r * k);
  const DVec target = plane_point(r, s, r.uniform(0.0, 2.0));
  Ray ray = make(o, target - o);
  if (r.coin()) {
    const DVec d = to_double(ray.dir);
    ray.dir = to_float(d / length(d));
  }
  return ray;
}

Ray inside_ray(Rng& r, const Shape& s) {
  // Origins on the surface: exactly for axis-aligned dyadic shapes (c + small dyadic in-plane
  // offsets), else rounded points of the plane.
  DVec o;
  if (s.axis_aligned) {
    const double a = r.below(9) - 4.0, b = r.below(9) - 4.0;
    o = s.c + (s.e1 * a + s.e2 * b) * (s.r / 8.0);
  } else {
    o = to_double(to_float(plane_point(r, s, r.unit())));
  }
  const DVec d = random_unit(r);
  return make(o, d * std::ldexp(1.0, r.below(5) - 2));
}

Ray degenerate_ray(Rng& r, const Shape& s) {
  const int mode = r.below(4);
  if (mode == 0) {
    DVec o = plane_point(r, s, r.uniform(0.0, 2.0));
    if (r.coin()) o += s.un * s.r;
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
    case Dist::kScale: return targeted_ray(r, s);  // the primitive carries the scale
    case Dist::kInside: return inside_ray(r, s);
    case Dist::kDegenerate: return degenerate_ray(r, s);
    case Dist::kInvalid: return targeted_ray(r, s);
  }
  return Ray{};
}

/// For one ray in eight: tfar at (or one ulp beside) the root in double, and for a quarter of
/// those tnear = tfar as well.
void maybe_end_near(Rng& r, Ray& ray, const Shape& s) {
  if (!r.one_in(8)) return;
  const DVec o = to_double(ray.org);
  const DVec d(canonical_dir(ray.dir.x), canonical_dir(ray.dir.y), canonical_dir(ray.dir.z));
  const double den = dot(s.n, d);
  double t = den != 0.0 ? dot(s.n, s.c - o) / den : 0.0;
  if (!std::isfinite(t) || t < 0.0) t = 0.0;
  float tf = detail::round_float(std::min(t, static_cast<double>(kMaxFloat)));
  const int nudge = r.below(3) - 1;
  if (nudge < 0) tf = std::nextafter(tf, -kMaxFloat);
  if (nudge > 0) tf = std::nextafter(tf, kMaxFloat);
  tf = std::clamp(tf, ray.tnear, kMaxFloat);
  ray.tfar = tf;
  if (r.one_in(4)) ray.tnear = tf;
}

Ray finish(Dist d, Rng& r, const Shape& sh) {
  Ray ray = draw(d, r, sh);
  if (d == Dist::kInvalid) corrupt(r, ray);
  else maybe_end_near(r, ray, sh);
  return ray;
}

}  // namespace

Disk disk_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamDisk + static_cast<std::uint64_t>(d), prim_index));
  return disk_of(d, r);
}

Ray disk_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Disk& disk) {
  Rng r(hash(seed, kStreamRay + kStreamDisk + static_cast<std::uint64_t>(d), index));
  return finish(d, r, shape_of(disk));
}

Plane plane_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamPlane + static_cast<std::uint64_t>(d), prim_index));
  return plane_of(d, r);
}

Ray plane_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Plane& plane) {
  Rng r(hash(seed, kStreamRay + kStreamPlane + static_cast<std::uint64_t>(d), index));
  return finish(d, r, shape_of(plane));
}

}  // namespace isect::gen
