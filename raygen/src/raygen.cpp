// Ray and primitive distributions (see isect/raygen.h and docs/distributions.md).
//
// Conventions: geometry is drawn in double and rounded to float once at the end; the only
// operations are +, −, ×, ÷, sqrt, ldexp, ilogb and nextafter, all exact or correctly rounded
// in IEEE arithmetic, so a case has the same bits on every machine and every build.
// "Dyadic" boxes have coordinates on a 1/16 grid and small extents, so that a ray written as
// target − k·d with a small-integer d and a power of two k passes exactly through `target`.
#include "isect/raygen.h"

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace isect::gen {
namespace {

// Stream numbers keep the primitive, ray and scene draws of every distribution independent.
constexpr std::uint64_t kStreamBox = 0x10, kStreamObb = 0x20, kStreamGrid = 0x30;
constexpr std::uint64_t kStreamRay = 0x100, kStreamScene = 0x1000;

std::uint64_t mix64(std::uint64_t z) {
  // SplitMix64 finalizer (Steele, Lea, Flood: "Fast splittable pseudorandom number generators", 2014).
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

/// Draws key-derived values in counter order: value n is mix64(key + n·γ). Local to one case.
class Rng {
 public:
  explicit Rng(std::uint64_t key) : key_(key) {}
  std::uint64_t next() { return mix64(key_ + (++n_) * 0x9e3779b97f4a7c15ull); }
  /// Integer in [0, n).
  int below(int n) { return static_cast<int>((next() >> 11) % static_cast<std::uint64_t>(n)); }
  bool coin() { return next() >> 63; }
  bool one_in(int n) { return below(n) == 0; }
  /// Double in [0, 1) with 53 random bits.
  double unit() { return static_cast<double>(next() >> 11) * 0x1p-53; }
  double uniform(double a, double b) { return a + (b - a) * unit(); }
  double sign() { return coin() ? 1.0 : -1.0; }
  /// Log-uniform-ish in [2^lo, 2^hi): a uniform octave, then a uniform significand.
  double octaves(int lo, int hi) {
    const int e = lo + below(hi - lo);  // drawn first: argument evaluation order is unspecified
    return std::ldexp(1.0 + unit(), e);
  }
  /// Non-zero integer in [-n, n].
  double small_int(int n) {
    const int k = 1 + below(n);
    return coin() ? k : -k;
  }

 private:
  std::uint64_t key_;
  std::uint64_t n_ = 0;
};

using DVec = glm::dvec3;

// Three small integers, drawn z first (the order GCC 12 evaluated the constructor's arguments in).
DVec small_int_vec(Rng& r) {
  const double z = r.small_int(4), y = r.small_int(4), x = r.small_int(4);
  return DVec(x, y, z);
}

DVec random_unit(Rng& r) {
  for (int tries = 0; tries < 64; ++tries) {
    // One draw per statement: the order of evaluation of function arguments is unspecified, and
    // compilers differ (these orders are the ones GCC 12 used when the streams were first fixed).
    const double z = r.uniform(-1, 1), y = r.uniform(-1, 1), x = r.uniform(-1, 1);
    const DVec v(x, y, z);
    const double l2 = v.x * v.x + v.y * v.y + v.z * v.z;
    if (l2 > 1e-4 && l2 <= 1.0) return v / std::sqrt(l2);
  }
  return {0, 0, 1};
}

double length(const DVec& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

glm::vec3 to_float(const DVec& v) { return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)}; }
DVec to_double(const glm::vec3& v) { return {v.x, v.y, v.z}; }

bool finite(double x) { return std::isfinite(x); }

/// The finite, ordered box the ray draws refer to, whatever the primitive (inverted or non-finite
/// primitives get a stand-in so rays still come near them).
struct Frame {
  Box box;       // ordered, finite (floats)
  DVec lo, hi, c, e;
  double size;   // largest extent, or a scale for flat and point boxes
  bool dyadic;   // coordinates on a coarse dyadic grid: exact aiming is possible
};

Frame make_frame(const Box& b, bool dyadic) {
  Frame f;
  for (int a = 0; a < 3; ++a) {
    float lo = b.lo[a], hi = b.hi[a];
    if (!std::isfinite(lo)) lo = std::isfinite(hi) ? hi - 1.0f : 0.0f;
    if (!std::isfinite(hi)) hi = lo + 1.0f;
    if (!std::isfinite(hi)) hi = lo;
    if (lo > hi) std::swap(lo, hi);
    f.box.lo[a] = lo;
    f.box.hi[a] = hi;
  }
  f.lo = to_double(f.box.lo);
  f.hi = to_double(f.box.hi);
  f.c = (f.lo + f.hi) * 0.5;
  f.e = f.hi - f.lo;
  const double extent = std::max({f.e.x, f.e.y, f.e.z});
  const double offset = std::max({std::fabs(f.c.x), std::fabs(f.c.y), std::fabs(f.c.z)});
  // A box far smaller than its float spacing cannot be approached from a distance of a few sizes.
  f.size = std::max({extent, offset * 0x1p-16, 0x1p-100});
  if (extent == 0.0 && offset == 0.0) f.size = 1.0;
  f.dyadic = dyadic;
  return f;
}

/// A float coordinate of the closed box on axis a: its lo, hi, or a point between.
float coordinate_in(Rng& r, const Frame& f, int a) {
  const float lo = f.box.lo[a], hi = f.box.hi[a];
  if (f.dyadic) return static_cast<float>(f.lo[a] + f.e[a] * (r.below(65) / 64.0));  // exact: a short dyadic
  const float x = static_cast<float>(f.lo[a] + f.e[a] * r.unit());
  return std::clamp(x, lo, hi);
}

DVec inside_point(Rng& r, const Frame& f) {
  return {coordinate_in(r, f, 0), coordinate_in(r, f, 1), coordinate_in(r, f, 2)};
}

/// A point just outside the silhouette of the box as seen from o: beyond the support of the box in
/// a direction w ⊥ (c − o), by 2 % … 50 %.
DVec outside_point(Rng& r, const Frame& f, const DVec& o) {
  DVec v = f.c - o;
  const double lv = length(v);
  v = lv > 0 ? v / lv : DVec(0, 0, 1);
  DVec w = random_unit(r);
  w -= v * (w.x * v.x + w.y * v.y + w.z * v.z);
  const double lw = length(w);
  w = lw > 1e-6 ? w / lw : DVec(v.y, v.z, v.x);
  double support = 0.5 * (std::fabs(w.x) * f.e.x + std::fabs(w.y) * f.e.y + std::fabs(w.z) * f.e.z);
  if (support == 0.0) support = f.size * 0.5;
  return f.c + w * (support * (1.0 + r.uniform(0.02, 0.5)));
}

/// A power of two near the frame's size, so that k·d stays exact for dyadic boxes.
double pow2_near(double size) { return std::ldexp(1.0, std::ilogb(size)); }

Ray make(const DVec& o, const DVec& d) {
  Ray ray;
  ray.org = to_float(o);
  ray.dir = to_float(d);
  return ray;
}

/// Ray from o through target (dir = target − o, times a random power of two).
Ray aimed(Rng& r, const DVec& o, const DVec& target) {
  Ray ray = make(o, target - o);
  const int k = r.below(9) - 4;
  for (int a = 0; a < 3; ++a) ray.dir[a] = std::ldexp(ray.dir[a], k);
  return ray;
}

/// A ray through `target` exactly when the frame is dyadic: direction of small integers (the
/// components given as 0 stay ±0 as requested), origin target − k·d.
Ray through(Rng& r, const Frame& f, const DVec& target, DVec d) {
  const double k = pow2_near(f.size) * std::ldexp(1.0, r.below(4));
  Ray ray;
  ray.dir = to_float(d);
  ray.org = to_float(target - k * d);
  return ray;
}

Ray targeted_ray(Rng& r, const Frame& f) {
  const double dist = f.size * r.uniform(1.5, 4.5);
  const DVec o = f.c + random_unit(r) * dist;
  const DVec target = r.coin() ? inside_point(r, f) : outside_point(r, f, o);
  return aimed(r, o, target);
}

Ray uniform_ray(Rng& r, const Frame& f) {
  const double z = r.uniform(-1.5, 1.5), y = r.uniform(-1.5, 1.5), x = r.uniform(-1.5, 1.5);
  const DVec o = f.c + DVec(x, y, z) * f.size;
  const double scale = std::ldexp(1.0, r.below(5) - 2);
  return make(o, random_unit(r) * scale);
}

/// Side (0 = lo, 1 = hi) and the inward sign there (+1 at lo, −1 at hi).
struct Side {
  int hi;
  double inward;
};
Side random_side(Rng& r) {
  const int hi = r.coin();
  return {hi, hi ? -1.0 : 1.0};
}

Ray grazing_ray(Rng& r, const Frame& f) {
  const int mode = r.below(3);
  if (mode == 2) {
    // Inside a face plane: o_a on the plane, d_a = ±0; the other two components aim at the face.
    const int a = r.below(3);
    const Side s = random_side(r);
    DVec target = inside_point(r, f);
    target[a] = s.hi ? f.hi[a] : f.lo[a];
    DVec d = small_int_vec(r);
    d[a] = 0.0;
    if (r.one_in(4)) d[(a + 1 + r.below(2)) % 3] = 0.0;  // along an edge direction as well
    Ray ray = through(r, f, target, d);
    ray.org[a] = s.hi ? f.box.hi[a] : f.box.lo[a];
    ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    return ray;
  }
  // Through a point of an edge (mode 0) or a vertex (mode 1).
  const int free_axis = mode == 0 ? r.below(3) : -1;
  DVec target;
  Side side[3];
  for (int a = 0; a < 3; ++a) {
    side[a] = random_side(r);
    target[a] = a == free_axis ? coordinate_in(r, f, a) : (side[a].hi ? f.hi[a] : f.lo[a]);
  }
  DVec d = small_int_vec(r);
  if (r.coin()) {
    // Touching only: leave the solid's local wedge/octant on both sides of the point — one fixed
    // axis moves outward for t > 0 and another moves outward for t < 0.
    int fixed[3], nf = 0;
    for (int a = 0; a < 3; ++a)
      if (a != free_axis) fixed[nf++] = a;
    const int i = r.below(nf);
    const int j = (i + 1 + r.below(nf - 1)) % nf;
    d[fixed[i]] = -side[fixed[i]].inward * std::fabs(d[fixed[i]]);
    d[fixed[j]] = side[fixed[j]].inward * std::fabs(d[fixed[j]]);
  }
  return through(r, f, target, d);
}

Ray axis_ray(Rng& r, const Frame& f) {
  const int zeros = 1 + r.below(2);
  bool zero[3] = {false, false, false};
  const int first = r.below(3);
  zero[first] = true;
  if (zeros == 2) zero[(first + 1 + r.below(2)) % 3] = true;
  const DVec target = inside_point(r, f);
  DVec d;
  for (int a = 0; a < 3; ++a) d[a] = zero[a] ? 0.0 : (r.coin() ? r.small_int(4) : r.small_int(4) * 0.25);
  Ray ray = through(r, f, target, d);
  for (int a = 0; a < 3; ++a) {
    if (!zero[a]) continue;
    ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    const int where = r.below(4);
    if (where == 0) ray.org[a] = f.box.lo[a];
    else if (where == 1) ray.org[a] = f.box.hi[a];
    else if (where == 2) ray.org[a] = static_cast<float>(r.uniform(f.lo[a] - 0.5 * f.e[a], f.hi[a] + 0.5 * f.e[a]));
    // else keep the target's coordinate (inside the slab)
  }
  if (r.one_in(4)) {
    // Origin exactly on a face plane of a moving axis too.
    for (int a = 0; a < 3; ++a)
      if (!zero[a]) {
        ray.org[a] = r.coin() ? f.box.lo[a] : f.box.hi[a];
        break;
      }
  }
  return ray;
}

Ray far_ray(Rng& r, const Frame& f) {
  const double dist = f.size * r.octaves(10, 24);
  const DVec o = f.c + random_unit(r) * dist;
  const DVec target = r.coin() ? inside_point(r, f) : outside_point(r, f, o);
  if (r.coin()) {
    DVec d = target - o;
    return make(o, d / length(d));
  }
  return aimed(r, o, target);
}

Ray inside_ray(Rng& r, const Frame& f) {
  DVec o = inside_point(r, f);
  const int mode = r.below(4);
  if (mode >= 2) {
    // On the surface: one face (mode 2), or an edge or a vertex (mode 3).
    const int n = mode == 2 ? 1 : 2 + r.below(2);
    const int first = r.below(3);
    for (int k = 0; k < n; ++k) {
      const int a = (first + k) % 3;
      o[a] = r.coin() ? f.hi[a] : f.lo[a];
    }
  }
  const double scale = std::ldexp(1.0, r.below(5) - 2);
  Ray ray = make(o, random_unit(r) * scale);
  for (int a = 0; a < 3; ++a) ray.org[a] = std::clamp(ray.org[a], f.box.lo[a], f.box.hi[a]);
  return ray;
}

float subnormal(Rng& r) {
  // |x| in [2^-149, 2^-126): below kMinNormal, so read as a signed zero by every kernel.
  const int e = -127 - r.below(23);
  const float x = static_cast<float>(std::ldexp(1.0 + r.unit(), e));
  return r.coin() ? x : -x;
}

Ray degenerate_ray(Rng& r, const Frame& f) {
  const int mode = r.below(4);
  if (mode == 0) {
    // Zero-length direction: a point query, often exactly at the (degenerate) primitive.
    Ray ray = make(r.coin() ? inside_point(r, f) : f.c + random_unit(r) * f.size, DVec(0));
    for (int a = 0; a < 3; ++a) ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    return ray;
  }
  Ray ray = targeted_ray(r, f);
  if (mode == 1) {
    const int n = 1 + r.below(3);
    const int first = r.below(3);
    for (int k = 0; k < n; ++k) ray.dir[(first + k) % 3] = subnormal(r);
  }
  return ray;
}

Ray draw(Dist dist, Rng& r, const Frame& f) {
  switch (dist) {
    case Dist::kUniform: return uniform_ray(r, f);
    case Dist::kTargeted: return targeted_ray(r, f);
    case Dist::kGrazing: return grazing_ray(r, f);
    case Dist::kAxis: return axis_ray(r, f);
    case Dist::kFar: return far_ray(r, f);
    case Dist::kScale: return targeted_ray(r, f);  // the frame carries the scale
    case Dist::kInside: return inside_ray(r, f);
    case Dist::kDegenerate: return degenerate_ray(r, f);
    case Dist::kInvalid: return targeted_ray(r, f);
  }
  return Ray{};
}

/// For one ray in eight: a finite tfar at (or one ulp beside) where the ray enters or leaves the
/// frame box, computed in double; a quarter of those also set tnear = tfar (a point segment).
void maybe_end_near(Rng& r, Ray& ray, const Frame& f) {
  if (!r.one_in(8)) return;
  double te = ray.tnear, tx = std::numeric_limits<double>::infinity();
  bool hit = true;
  for (int a = 0; a < 3; ++a) {
    const double d = canonical_dir(ray.dir[a]), o = ray.org[a];
    if (d == 0.0) {
      if (o < f.lo[a] || o > f.hi[a]) hit = false;
      continue;
    }
    double t0 = (f.lo[a] - o) / d, t1 = (f.hi[a] - o) / d;
    if (t0 > t1) std::swap(t0, t1);
    te = std::max(te, t0);
    tx = std::min(tx, t1);
  }
  double t;
  if (hit && te <= tx) {
    t = (r.coin() || !finite(tx)) ? te : tx;
  } else {
    // Closest approach to the centre.
    const DVec d = to_double(ray.dir), o = to_double(ray.org);
    const double dd = d.x * d.x + d.y * d.y + d.z * d.z;
    const DVec oc = f.c - o;
    t = dd > 0 ? (oc.x * d.x + oc.y * d.y + oc.z * d.z) / dd : 0.0;
  }
  float tf = static_cast<float>(std::clamp(t, 0.0, static_cast<double>(kMaxFloat)));
  const int nudge = r.below(3) - 1;
  if (nudge < 0) tf = std::nextafter(tf, -kMaxFloat);
  if (nudge > 0) tf = std::nextafter(tf, kMaxFloat);
  tf = std::clamp(tf, ray.tnear, kMaxFloat);
  ray.tfar = tf;
  if (r.one_in(4)) ray.tnear = tf;
}

/// Makes a ray invalid in one of the ways is_valid() rejects.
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
      ray.tnear = static_cast<float>(r.uniform(0, 4));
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

// ---------------------------------------------------------------------------------------------
// Primitives

Box general_box(Rng& r) {
  Box b;
  for (int a = 0; a < 3; ++a) {
    const double c = r.uniform(-8, 8), h = r.octaves(-3, 3);
    b.lo[a] = static_cast<float>(c - h);
    b.hi[a] = static_cast<float>(c + h);
  }
  return b;
}

Box dyadic_box(Rng& r) {
  Box b;
  for (int a = 0; a < 3; ++a) {
    const double c = (r.below(257) - 128) / 16.0, h = (1 + r.below(64)) / 16.0;
    b.lo[a] = static_cast<float>(c - h);
    b.hi[a] = static_cast<float>(c + h);
  }
  return b;
}

Box scale_box(Rng& r) {
  const double size = r.octaves(-100, 100), offset = r.octaves(-100, 100);
  const DVec c = random_unit(r) * offset;
  Box b;
  for (int a = 0; a < 3; ++a) {
    const double h = size * r.uniform(0.25, 1.0);
    b.lo[a] = static_cast<float>(c[a] - h);
    b.hi[a] = static_cast<float>(c[a] + h);
  }
  return b;
}

Box degenerate_box(Rng& r) {
  Box b = r.coin() ? dyadic_box(r) : general_box(r);
  const int a = r.below(3);
  switch (r.below(6)) {
    case 0: b.lo[a] = b.hi[a]; break;  // flat
    case 1:                              // a segment
      b.lo[a] = b.hi[a];
      b.hi[(a + 1) % 3] = b.lo[(a + 1) % 3];
      break;
    case 2: b.hi = b.lo; break;  // a point
    case 3:                      // inverted on one axis, by one ulp or by its size
      if (r.coin()) b.hi[a] = std::nextafter(b.lo[a], -kMaxFloat);
      else std::swap(b.lo[a], b.hi[a]);
      break;
    case 4:  // subnormal extents around 0
      for (int k = 0; k < 3; ++k) {
        const float s = std::fabs(subnormal(r));
        b.lo[k] = -s;
        b.hi[k] = r.coin() ? s : 0.0f;
      }
      break;
    default: {  // a non-finite coordinate
      const float bad[3] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity()};
      (r.coin() ? b.lo : b.hi)[a] = bad[r.below(3)];
      break;
    }
  }
  return b;
}

bool dyadic_dist(Dist d) { return d == Dist::kGrazing || d == Dist::kAxis; }

Box box_of(Dist dist, Rng& r) {
  switch (dist) {
    case Dist::kGrazing:
    case Dist::kAxis: return dyadic_box(r);
    case Dist::kScale: return scale_box(r);
    case Dist::kDegenerate: return degenerate_box(r);
    default: return r.coin() ? dyadic_box(r) : general_box(r);
  }
}

bool is_dyadic_box(const Box& b) {
  // Coordinates on the 1/16 grid within ±16: what dyadic_box produces.
  for (int a = 0; a < 3; ++a)
    for (float x : {b.lo[a], b.hi[a]})
      if (!(std::fabs(x) <= 16.0f) || x * 16.0f != std::trunc(x * 16.0f)) return false;
  return true;
}

glm::mat3 random_rotation(Rng& r) {
  double q[4] = {0, 0, 0, 1};
  for (int tries = 0; tries < 64; ++tries) {
    double v[4], l2 = 0;
    for (double& x : v) {
      x = r.uniform(-1, 1);
      l2 += x * x;
    }
    if (l2 > 1e-4 && l2 <= 1.0) {
      const double l = std::sqrt(l2);
      for (int k = 0; k < 4; ++k) q[k] = v[k] / l;
      break;
    }
  }
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  // Columns of the rotation matrix of the unit quaternion (x, y, z, w).
  const DVec c0(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y));
  const DVec c1(2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x));
  const DVec c2(2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y));
  return glm::mat3(to_float(c0), to_float(c1), to_float(c2));
}

glm::mat3 signed_permutation(Rng& r) {
  int perm[3] = {0, 1, 2};
  for (int k = 2; k > 0; --k) std::swap(perm[k], perm[r.below(k + 1)]);
  glm::mat3 m(0.0f);
  for (int i = 0; i < 3; ++i) m[i][perm[i]] = r.coin() ? 1.0f : -1.0f;
  return m;
}

/// For a signed permutation: the column i that has its ±1 in row j, else −1.
int permutation_column(const glm::mat3& m, int j) {
  int found = -1;
  for (int i = 0; i < 3; ++i) {
    for (int row = 0; row < 3; ++row) {
      const float x = m[i][row];
      if (x == 0.0f) continue;
      if (std::fabs(x) != 1.0f) return -1;
      if (row == j) {
        if (found >= 0) return -1;
        found = i;
      }
    }
  }
  return found;
}

bool is_signed_permutation(const glm::mat3& m) {
  int seen = 0;
  for (int j = 0; j < 3; ++j) {
    const int i = permutation_column(m, j);
    if (i < 0) return false;
    seen |= 1 << i;
  }
  return seen == 7;
}

/// Whether p is in the OBB by a double evaluation of the slab coordinates (exact for
/// signed-permutation axes with nearby magnitudes; otherwise good to ~1e-16 relative).
bool inside_double(const glm::vec3& p, const Obb& b, const glm::vec3& c) {
  for (int i = 0; i < 3; ++i) {
    double s = 0;
    for (int j = 0; j < 3; ++j) s += static_cast<double>(b.axes[i][j]) * (static_cast<double>(p[j]) - c[j]);
    if (!(std::fabs(s) <= b.half[i])) return false;
  }
  return true;
}

}  // namespace

std::uint64_t hash(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  std::uint64_t h = mix64(seed ^ 0x6a09e667f3bcc909ull);
  h = mix64(h ^ (stream * 0x9e3779b97f4a7c15ull));
  return mix64(h + index * 0xd1b54a32d192ed03ull);
}

std::string_view dist_name(Dist d) {
  switch (d) {
    case Dist::kUniform: return "uniform";
    case Dist::kTargeted: return "targeted";
    case Dist::kGrazing: return "grazing";
    case Dist::kAxis: return "axis";
    case Dist::kFar: return "far";
    case Dist::kScale: return "scale";
    case Dist::kInside: return "inside";
    case Dist::kDegenerate: return "degenerate";
    case Dist::kInvalid: return "invalid";
  }
  return "?";
}

std::optional<Dist> parse_dist(std::string_view name) {
  for (Dist d : kAllDists)
    if (dist_name(d) == name) return d;
  return std::nullopt;
}

Box box_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamBox + static_cast<std::uint64_t>(d), prim_index));
  return box_of(d, r);
}

Ray box_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Box& b) {
  Rng r(hash(seed, kStreamRay + kStreamBox + static_cast<std::uint64_t>(d), index));
  const Frame f = make_frame(b, dyadic_dist(d) || is_dyadic_box(b));
  Ray ray = draw(d, r, f);
  if (d == Dist::kInvalid) corrupt(r, ray);
  else maybe_end_near(r, ray, f);
  return ray;
}

Obb obb_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamObb + static_cast<std::uint64_t>(d), prim_index));
  const Box b = box_of(d, r);
  Obb o;
  // Centre and half-extents in double, rounded once (exact for dyadic boxes).
  for (int a = 0; a < 3; ++a) {
    o.center[a] = static_cast<float>((static_cast<double>(b.lo[a]) + b.hi[a]) * 0.5);
    o.half[a] = static_cast<float>((static_cast<double>(b.hi[a]) - b.lo[a]) * 0.5);
  }
  const bool permute = d == Dist::kAxis || (d == Dist::kGrazing && r.coin());
  o.axes = permute ? signed_permutation(r) : random_rotation(r);
  if (d == Dist::kDegenerate && r.one_in(4)) o.axes[r.below(3)] = glm::vec3(0.0f);  // a zero axis
  return o;
}

Ray obb_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Obb& b) {
  Rng r(hash(seed, kStreamRay + kStreamObb + static_cast<std::uint64_t>(d), index));
  // Draw in the local frame (slab coordinates), where the OBB is the box [−half, half].
  Box local;
  for (int a = 0; a < 3; ++a) {
    const float h = std::isfinite(b.half[a]) ? b.half[a] : 1.0f;
    local.lo[a] = -h;
    local.hi[a] = h;
  }
  const bool permutation = is_signed_permutation(b.axes);
  const Frame f = make_frame(local, permutation && is_dyadic_box(local));
  Ray l = draw(d, r, f);
  if (d != Dist::kInvalid) maybe_end_near(r, l, f);
  glm::vec3 c = b.center;
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(c[a])) c[a] = 0.0f;
  const DVec lo = to_double(l.org);
  auto world_org = [&](double shrink) {
    glm::vec3 o;
    if (permutation) {
      // Each world component is ± one local component: exact for dyadic boxes, keeps on-plane origins.
      for (int j = 0; j < 3; ++j) {
        const int i = permutation_column(b.axes, j);
        o[j] = static_cast<float>(c[j] + static_cast<double>(b.axes[i][j]) * (lo[i] * shrink));
      }
      return o;
    }
    DVec p = to_double(c);
    for (int i = 0; i < 3; ++i) p += to_double(b.axes[i]) * (lo[i] * shrink);
    return to_float(p);
  };
  Ray w = l;
  w.org = world_org(1.0);
  if (permutation) {
    for (int j = 0; j < 3; ++j) {
      const int i = permutation_column(b.axes, j);
      w.dir[j] = b.axes[i][j] * l.dir[i];  // keeps ±0
    }
  } else {
    DVec dir(0);
    for (int i = 0; i < 3; ++i) dir += to_double(b.axes[i]) * static_cast<double>(l.dir[i]);
    w.dir = to_float(dir);
    if (d == Dist::kDegenerate) {
      // Keep the local subnormal components' character in world space.
      for (int a = 0; a < 3; ++a)
        if (std::fabs(l.dir[a]) < kMinNormal && l.dir[a] != 0.0f) w.dir[a] = l.dir[a];
    }
  }
  if (d == Dist::kInside) {
    // Rounding to world floats (and axes orthonormal only to float precision) can push a surface
    // point out: pull it towards the centre by growing fractions until it is inside.
    for (int k = 0; k < 24 && !inside_double(w.org, b, c); ++k) w.org = world_org(1.0 - std::ldexp(1.0, k - 24));
  }
  if (d == Dist::kInvalid) corrupt(r, w);
  return w;
}

Grid grid_for(Dist d, std::uint64_t seed, std::uint64_t prim_index) {
  Rng r(hash(seed, kStreamGrid + static_cast<std::uint64_t>(d), prim_index));
  Grid g;
  const Box b = d == Dist::kDegenerate ? (r.coin() ? dyadic_box(r) : general_box(r)) : box_of(d, r);
  g.lo = b.lo;
  g.hi = b.hi;
  for (int a = 0; a < 3; ++a) {
    if (!(g.lo[a] < g.hi[a])) g.hi[a] = std::nextafter(g.lo[a], kMaxFloat);  // collapsed scale boxes
    g.cells[a] = dyadic_dist(d) ? 1 << r.below(5) : 1 + r.below(16);
  }
  if (d == Dist::kDegenerate) {
    const int a = r.below(3);
    switch (r.below(6)) {
      case 0: g.hi[a] = g.lo[a]; break;
      case 1: std::swap(g.lo[a], g.hi[a]); break;
      case 2: g.cells[a] = -r.below(3); break;
      case 3: g.lo[a] = std::numeric_limits<float>::quiet_NaN(); break;
      case 4:  // valid but a few floats thick: many cells share a boundary
        g.hi[a] = std::nextafter(std::nextafter(g.lo[a], kMaxFloat), kMaxFloat);
        g.cells[a] = 16;
        break;
      default:  // valid, far from the origin: boundaries collapse onto few floats
        g.lo[a] = 0x1p24f;
        g.hi[a] = 0x1p24f + 8.0f;
        g.cells[a] = 16;
        break;
    }
  }
  return g;
}

Ray grid_ray(Dist d, std::uint64_t seed, std::uint64_t index, const Grid& g) {
  Rng r(hash(seed, kStreamRay + kStreamGrid + static_cast<std::uint64_t>(d), index));
  const Frame f = make_frame(Box{g.lo, g.hi}, dyadic_dist(d));
  Ray ray = draw(d, r, f);
  const bool snap = d != Dist::kInvalid && d != Dist::kDegenerate && !is_degenerate(g) && r.coin();
  if (snap) {
    auto boundary = [&](int a) { return grid_boundary(g, a, r.below(g.cells[a] + 1)); };
    if (r.coin()) {
      // Inside a boundary plane: d_a = ±0 with o_a on a cell boundary.
      const int a = r.below(3);
      ray.org[a] = boundary(a);
      ray.dir[a] = r.coin() ? 0.0f : -0.0f;
    } else {
      // Through a cell edge (two boundary coordinates) or a cell corner (three).
      DVec target = inside_point(r, f);
      const int n = 2 + r.below(2), first = r.below(3);
      for (int k = 0; k < n; ++k) target[(first + k) % 3] = boundary((first + k) % 3);
      ray = through(r, f, target, small_int_vec(r));
    }
  }
  if (d == Dist::kInvalid) corrupt(r, ray);
  else maybe_end_near(r, ray, f);
  return ray;
}

std::vector<Box> random_boxes(std::uint64_t seed, int count) {
  std::vector<Box> out;
  if (count <= 0) return out;
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    Rng r(hash(seed, kStreamScene, static_cast<std::uint64_t>(i)));
    const int kind = i == 0 ? 0 : r.below(8);
    const Box& prev = out.empty() ? Box{} : out[static_cast<std::size_t>(r.below(i))];
    Box b = dyadic_box(r);
    if (kind == 1 || kind == 2) {
      // Overlapping the earlier box: its lo corner inside it.
      const Frame f = make_frame(prev, true);
      const DVec p = inside_point(r, f);
      for (int a = 0; a < 3; ++a) {
        b.lo[a] = static_cast<float>(p[a]);
        b.hi[a] = static_cast<float>(p[a] + (1 + r.below(64)) / 16.0);
      }
    } else if (kind == 3 || kind == 4) {
      // Sharing a face exactly with the earlier box (touching from the outside), overlapping it on
      // the other two axes.
      const int a = r.below(3);
      for (int k = 0; k < 3; ++k) {
        if (k == a) continue;
        b.lo[k] = prev.lo[k] - static_cast<float>(r.below(8) / 16.0);
        b.hi[k] = prev.hi[k] + static_cast<float>(r.below(8) / 16.0);
      }
      const float depth = static_cast<float>((1 + r.below(32)) / 16.0);
      if (r.coin()) {
        b.lo[a] = prev.hi[a];
        b.hi[a] = prev.hi[a] + depth;
      } else {
        b.hi[a] = prev.lo[a];
        b.lo[a] = prev.lo[a] - depth;
      }
    } else if (kind == 5) {
      b = prev;  // coincident copy: equal t, the id decides
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace isect::gen
