// Generated closed meshes and leak rays (see isect/mesh_gen.h).
//
// Angles are fractions of a turn, k/n with integers k and n, reduced to the first octant with
// integer arithmetic; sine and cosine there come from their Taylor polynomials (error below 10^-20
// for |x| ≤ π/4, well under the double rounding), evaluated by Horner's rule with contraction off.
// So the vertices are the same on every build, whichever sin/cos libm would have picked, and the
// symmetric vertices of the sphere are exact mirror images of each other.
#include "isect/mesh_gen.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "counter_rng.h"
#include "isect/raygen.h"

namespace isect::gen {
namespace {

using detail::DVec;
using detail::Rng;
using detail::to_double;
using detail::to_float;

constexpr std::uint64_t kStreamLeak = 0x3000;

constexpr double kHalfPi = 0x1.921fb54442d18p+0;  // π/2 rounded to double

/// sin x for |x| ≤ π/4: x·(1 − x²/(2·3)·(1 − x²/(4·5)·(…(1 − x²/(18·19))))).
double sin_poly(double x) {
  const double x2 = x * x;
  double p = 1.0;
  for (int k = 9; k >= 1; --k) p = 1.0 - x2 / ((2.0 * k) * (2.0 * k + 1.0)) * p;
  return x * p;
}

/// cos x for |x| ≤ π/4: 1 − x²/(1·2)·(1 − x²/(3·4)·(…(1 − x²/(19·20)))).
double cos_poly(double x) {
  const double x2 = x * x;
  double p = 1.0;
  for (int k = 10; k >= 1; --k) p = 1.0 - x2 / ((2.0 * k - 1.0) * (2.0 * k)) * p;
  return p;
}

struct SinCos {
  double s, c;
};

/// sin and cos of the angle 2π·k/n.
SinCos sincos_turn(std::int64_t k, std::int64_t n) {
  k %= n;
  if (k < 0) k += n;
  // 2π·k/n = q·π/2 + φ with φ = (π/2)·rem/n ∈ [0, π/2).
  const std::int64_t q = 4 * k / n, rem = 4 * k - q * n;
  double s, c;
  if (2 * rem <= n) {
    const double x = kHalfPi * (static_cast<double>(rem) / static_cast<double>(n));
    s = sin_poly(x);
    c = cos_poly(x);
  } else {
    // φ = π/2 − ψ with ψ ∈ (0, π/4): sin φ = cos ψ, cos φ = sin ψ.
    const double x = kHalfPi * (static_cast<double>(n - rem) / static_cast<double>(n));
    s = cos_poly(x);
    c = sin_poly(x);
  }
  switch (q) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}

[[noreturn]] void bad_argument(const char* function, const std::string& what) {
  throw std::invalid_argument(std::string("isect::gen::") + function + ": " + what);
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

std::int32_t as_index(std::size_t i) { return static_cast<std::int32_t>(i); }

}  // namespace

Mesh uv_sphere(glm::vec3 center, float radius, int n_lon, int n_lat) {
  if (n_lon < 3) bad_argument("uv_sphere", "n_lon must be at least 3 (got " + std::to_string(n_lon) + ")");
  if (n_lat < 2) bad_argument("uv_sphere", "n_lat must be at least 2 (got " + std::to_string(n_lat) + ")");
  if (static_cast<std::int64_t>(n_lon) * (n_lat - 1) > (std::int64_t{1} << 26))
    bad_argument("uv_sphere", "more than 2^26 vertices requested");
  if (!finite(center)) bad_argument("uv_sphere", "centre is not finite");
  if (!(std::isfinite(radius) && radius > 0.0f)) bad_argument("uv_sphere", "radius must be finite and > 0");

  const DVec c = to_double(center);
  const double r = radius;
  Mesh m;
  const std::size_t rings = static_cast<std::size_t>(n_lat - 1), lon = static_cast<std::size_t>(n_lon);
  m.vertices.reserve(rings * lon + 2);
  m.vertices.push_back(to_float(c + DVec(0, 0, r)));
  std::vector<SinCos> around(lon);
  for (std::size_t i = 0; i < lon; ++i) around[i] = sincos_turn(static_cast<std::int64_t>(i), n_lon);
  for (std::size_t j = 1; j <= rings; ++j) {
    const SinCos polar = sincos_turn(static_cast<std::int64_t>(j), 2 * static_cast<std::int64_t>(n_lat));
    for (std::size_t i = 0; i < lon; ++i) {
      const DVec p(polar.s * around[i].c, polar.s * around[i].s, polar.c);
      m.vertices.push_back(to_float(c + p * r));
    }
  }
  m.vertices.push_back(to_float(c - DVec(0, 0, r)));

  const std::int32_t north = 0, south = as_index(m.vertices.size() - 1);
  auto ring = [&](std::size_t j, std::size_t i) { return as_index(1 + (j - 1) * lon + i % lon); };
  m.faces.reserve(2 * lon * rings);
  for (std::size_t i = 0; i < lon; ++i) m.faces.push_back({north, ring(1, i), ring(1, i + 1)});
  for (std::size_t j = 1; j < rings; ++j)
    for (std::size_t i = 0; i < lon; ++i) {
      // Upper ring j, lower ring j + 1; φ grows counter-clockwise seen from +z.
      const std::int32_t a = ring(j, i), b = ring(j + 1, i), cc = ring(j + 1, i + 1), d = ring(j, i + 1);
      m.faces.push_back({a, b, cc});
      m.faces.push_back({a, cc, d});
    }
  for (std::size_t i = 0; i < lon; ++i) m.faces.push_back({ring(rings, i), south, ring(rings, i + 1)});
  return m;
}

Mesh tessellated_cube(glm::vec3 center, float half, int n) {
  if (n < 1 || n > 1024) bad_argument("tessellated_cube", "n must be in 1 … 1024 (got " + std::to_string(n) + ")");
  if (!finite(center)) bad_argument("tessellated_cube", "centre is not finite");
  if (!(std::isfinite(half) && half > 0.0f)) bad_argument("tessellated_cube", "half must be finite and > 0");

  const DVec c = to_double(center);
  const double h = half;
  Mesh m;
  m.vertices.reserve(6 * static_cast<std::size_t>(n) * static_cast<std::size_t>(n) + 2);
  m.faces.reserve(12 * static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
  // Surface grid points (i, j, k) ∈ [0, n]^3 get an index the first time a face uses them.
  std::unordered_map<std::uint64_t, std::int32_t> index;
  index.reserve(m.vertices.capacity());
  auto vertex = [&](int i, int j, int k) {
    const std::uint64_t key = (static_cast<std::uint64_t>(i) << 42) | (static_cast<std::uint64_t>(j) << 21) |
                              static_cast<std::uint64_t>(k);
    const auto [it, added] = index.try_emplace(key, as_index(m.vertices.size()));
    if (added) {
      const int g[3] = {i, j, k};
      DVec p;
      for (int a = 0; a < 3; ++a) p[a] = c[a] + h * (static_cast<double>(2 * g[a] - n) / static_cast<double>(n));
      m.vertices.push_back(to_float(p));
    }
    return it->second;
  };
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, cc = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      auto at = [&](int s, int t) {
        int g[3];
        g[a] = side ? n : 0;
        g[b] = s;
        g[cc] = t;
        return vertex(g[0], g[1], g[2]);
      };
      for (int s = 0; s < n; ++s)
        for (int t = 0; t < n; ++t) {
          const std::int32_t p00 = at(s, t), p10 = at(s + 1, t), p11 = at(s + 1, t + 1), p01 = at(s, t + 1);
          // e_b × e_c = e_a: (p00, p10, p11) faces +a; the −a face takes the reverse order.
          if (side) {
            m.faces.push_back({p00, p10, p11});
            m.faces.push_back({p00, p11, p01});
          } else {
            m.faces.push_back({p00, p11, p10});
            m.faces.push_back({p00, p01, p11});
          }
        }
    }
  }
  return m;
}

Mesh transformed(const Mesh& m, glm::vec3 offset, float scale) {
  Mesh out;
  out.faces = m.faces;
  out.vertices.reserve(m.vertices.size());
  const DVec o = to_double(offset);
  const double s = scale;
  for (const glm::vec3& p : m.vertices) out.vertices.push_back(to_float(to_double(p) * s + o));
  return out;
}

bool is_closed_manifold(const Mesh& m) {
  if (m.faces.empty()) return false;
  const std::int64_t nv = static_cast<std::int64_t>(m.vertices.size());
  auto key = [](std::int32_t a, std::int32_t b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
  };
  std::vector<std::uint64_t> directed;
  directed.reserve(3 * m.faces.size());
  // Per vertex the link edge opposite it in each face: (vertex, from, to) with from → to the
  // face's next two corners.
  struct Link {
    std::int32_t v, from, to;
  };
  std::vector<Link> links;
  links.reserve(3 * m.faces.size());
  for (const auto& f : m.faces) {
    for (int k = 0; k < 3; ++k)
      if (f[k] < 0 || f[k] >= nv) return false;
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) return false;
    for (int k = 0; k < 3; ++k) {
      directed.push_back(key(f[k], f[(k + 1) % 3]));
      links.push_back({f[k], f[(k + 1) % 3], f[(k + 2) % 3]});
    }
  }
  std::sort(directed.begin(), directed.end());
  if (std::adjacent_find(directed.begin(), directed.end()) != directed.end()) return false;  // an edge used twice the same way
  for (std::uint64_t e : directed) {
    const std::uint64_t reverse = (e << 32) | (e >> 32);
    if (!std::binary_search(directed.begin(), directed.end(), reverse)) return false;  // a boundary edge
  }
  // With every edge paired, the links around a vertex form disjoint cycles; one cycle = one fan.
  std::sort(links.begin(), links.end(), [](const Link& x, const Link& y) {
    return x.v != y.v ? x.v < y.v : x.from < y.from;
  });
  for (std::size_t begin = 0; begin < links.size();) {
    std::size_t end = begin;
    while (end < links.size() && links[end].v == links[begin].v) ++end;
    std::size_t steps = 0;
    std::int32_t at = links[begin].from;
    do {
      const auto it = std::lower_bound(links.begin() + static_cast<std::ptrdiff_t>(begin),
                                       links.begin() + static_cast<std::ptrdiff_t>(end), at,
                                       [](const Link& l, std::int32_t from) { return l.from < from; });
      if (it == links.begin() + static_cast<std::ptrdiff_t>(end) || it->from != at) return false;
      at = it->to;
      ++steps;
    } while (at != links[begin].from && steps <= end - begin);
    if (steps != end - begin) return false;
    begin = end;
  }
  return true;
}

LeakRay leak_ray(const Mesh& m, glm::vec3 inside, std::uint64_t seed, std::uint64_t index) {
  if (m.faces.empty()) bad_argument("leak_ray", "mesh has no faces");
  if (m.faces.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    bad_argument("leak_ray", "too many faces");
  Rng r(hash(seed, kStreamLeak, index));
  const int f = r.below(static_cast<int>(m.faces.size()));
  const auto& face = m.faces[static_cast<std::size_t>(f)];
  DVec v[3];
  for (int k = 0; k < 3; ++k) {
    if (face[k] < 0 || static_cast<std::size_t>(face[k]) >= m.vertices.size())
      bad_argument("leak_ray", "face " + std::to_string(f) + " has a vertex index out of range");
    v[k] = to_double(m.vertices[static_cast<std::size_t>(face[k])]);
  }
  LeakRay out;
  out.face = f;
  out.target = static_cast<LeakTarget>(index % 3);
  switch (out.target) {
    case LeakTarget::kFace: {
      // Weights (i, j, k)/64 scaled by a random fraction of the remaining 61/64: all ≥ 1/64.
      const double a = r.unit(), b = r.unit();
      const double lo = std::min(a, b), hi = std::max(a, b);
      const double w0 = (1.0 + 61.0 * lo) / 64.0, w1 = (1.0 + 61.0 * (hi - lo)) / 64.0;
      const double w2 = 1.0 - w0 - w1;
      out.point = to_float(v[0] * w0 + v[1] * w1 + v[2] * w2);
      break;
    }
    case LeakTarget::kEdge: {
      const int e = r.below(3);
      const DVec& a = v[e];
      const DVec& b = v[(e + 1) % 3];
      out.point = to_float(a + (b - a) * r.unit());
      break;
    }
    case LeakTarget::kVertex: out.point = m.vertices[static_cast<std::size_t>(face[r.below(3)])]; break;
  }
  out.ray.org = inside;
  out.ray.dir = to_float(to_double(out.point) - to_double(inside));
  out.ray.tnear = 0.0f;
  out.ray.tfar = kMaxFloat;
  return out;
}

}  // namespace isect::gen
