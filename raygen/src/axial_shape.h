// The shapes around an axis (cylinders, cones) as the ray distributions see them, and the ray
// helpers both draw with (raygen/src/cylinder.cpp, raygen/src/cone.cpp).
#pragma once

#include <algorithm>
#include <cmath>

#include "counter_rng.h"
#include "surface_cases.h"

namespace isect::gen::axial {

using detail::cross;
using detail::DVec;
using detail::dot;
using detail::length;
using detail::random_unit;
using detail::Rng;
using detail::to_double;
using detail::to_float;

inline bool is_float(const DVec& v) { return to_double(to_float(v)) == v; }

/// A cylinder (or a cone with its larger radius) as the ray draws see it (finite stand-ins for bad values): p0, the unit axis, its
/// length, the radius, the centre, the size max(r, len/2) and a frame (e1, e2) perpendicular to the
/// axis — the other two coordinate axes, exactly, when the axis is axis-aligned.
struct Shape {
  DVec p0{0.0}, ax{0, 0, 1}, e1{1, 0, 0}, e2{0, 1, 0}, c{0.0};
  double len = 1.0, r = 1.0, size = 1.0;
  bool aligned = false;
};

inline Shape shape_of(glm::vec3 p0f, glm::vec3 p1f, float radius) {
  Shape s;
  DVec p1(0.0);
  for (int a = 0; a < 3; ++a) {
    s.p0[a] = std::isfinite(p0f[a]) ? static_cast<double>(p0f[a]) : 0.0;
    p1[a] = std::isfinite(p1f[a]) ? static_cast<double>(p1f[a]) : 0.0;
  }
  DVec axis = p1 - s.p0;
  s.len = length(axis);
  if (!(s.len > 0.0) || !std::isfinite(s.len)) {
    axis = DVec(0, 0, 1);
    s.len = 1.0;
  }
  s.ax = axis / s.len;
  const double r = std::fabs(static_cast<double>(radius));
  s.r = std::isfinite(r) && r > 0.0 ? r : 1.0;
  s.c = s.p0 + s.ax * (s.len / 2.0);
  s.size = std::max(s.r, s.len / 2.0);
  int zeros = 0, k = 2;
  for (int a = 0; a < 3; ++a) {
    if (s.ax[a] == 0.0) ++zeros;
    else k = a;
  }
  s.aligned = zeros == 2;
  if (s.aligned) {
    s.e1 = DVec(0.0);
    s.e2 = DVec(0.0);
    s.e1[(k + 1) % 3] = 1.0;
    s.e2[(k + 2) % 3] = 1.0;
  } else {
    const DVec helper = std::fabs(s.ax.x) < 0.5 ? DVec(1, 0, 0) : DVec(0, 1, 0);
    s.e1 = cross(s.ax, helper);
    s.e1 /= length(s.e1);
    s.e2 = cross(s.ax, s.e1);
  }
  return s;
}

inline Ray make(const DVec& o, const DVec& d) {
  Ray ray;
  ray.org = to_float(o);
  ray.dir = to_float(d);
  return ray;
}

/// A unit vector perpendicular to the axis, at a random angle.
inline DVec radial(Rng& r, const Shape& s) {
  DVec w = random_unit(r);
  w -= s.ax * dot(w, s.ax);
  const double l = length(w);
  return l > 1e-6 ? w / l : s.e1;
}

/// The point at axial parameter h (0 … len) and distance rho·r from the axis.
inline DVec point(Rng& r, const Shape& s, double h, double rho) { return s.p0 + s.ax * h + radial(r, s) * (rho * s.r); }

/// From o towards `target`; the direction scaled by 2^-4 … 2^4.
inline Ray aim(Rng& r, const DVec& o, const DVec& target) {
  Ray ray = make(o, target - o);
  const int k = r.below(9) - 4;
  for (int a = 0; a < 3; ++a) ray.dir[a] = std::ldexp(ray.dir[a], k);
  return ray;
}

/// An origin 1.5 … 4 sizes from the centre.
inline DVec outside(Rng& r, const Shape& s) {
  const DVec u = random_unit(r);
  const double k = r.uniform(1.5, 4.0);
  return s.c + u * (k * s.size);
}

}  // namespace isect::gen::axial
