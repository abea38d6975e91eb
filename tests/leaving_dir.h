// Shared by the reintersection tests (triangle_reintersect_test.cpp, sphere_reintersect_test.cpp):
// random unit vectors and directions that leave a surface at a chosen angle, in double.
#pragma once

#include <glm/vec3.hpp>

#include <cmath>
#include <random>

namespace isect::test {

inline glm::dvec3 unit_vector(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (;;) {
    const glm::dvec3 w(g(rng), g(rng), g(rng));
    const double n = std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
    if (n > 1e-3) return w / n;
  }
}

inline double ddot(const glm::dvec3& a, const glm::dvec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

/// A direction leaving the plane of unit normal n towards side (±1): the cosine to the normal is
/// drawn by `kind` — uniform, log-uniform down to 2^-20, cosine-weighted (a diffuse bounce), or
/// log-uniform between 2^-24 and 2^-12 (rays that all but run along the surface). Returns false
/// when the float direction lies too close to the plane for the side to be clear in double.
inline bool leaving_dir(std::mt19937_64& rng, const glm::dvec3& n, int side, int kind, glm::vec3& out) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  glm::dvec3 w = unit_vector(rng);
  glm::dvec3 t = w - ddot(w, n) * n;
  const double tn = std::sqrt(ddot(t, t));
  if (tn < 1e-6) return false;
  t /= tn;
  double c = 0.0;
  switch (kind) {
    case 0: c = unit(rng); break;
    case 1: c = std::exp2(-20.0 * unit(rng)); break;
    case 2: c = std::sqrt(unit(rng)); break;
    default: c = std::exp2(-12.0 - 12.0 * unit(rng)); break;
  }
  const glm::dvec3 d = side * c * n + std::sqrt(std::fmax(0.0, 1.0 - c * c)) * t;
  out = glm::vec3(d);
  const double s = ddot(glm::dvec3(out), n);
  return s * side > 1e-12;
}

}  // namespace isect::test
