// Sphere error sweeps (see isect/campaign/sphere_sweep.h).
//
// Cases come from a counter-based draw of their own (SplitMix64 of key + n·γ, the key from
// isect::gen::hash), so each row is reproducible on its own and independent of the others. The
// geometry is built in double and rounded to float once; the exact reference decides.
#include "isect/campaign/sphere_sweep.h"

#include <cmath>
#include <stdexcept>

#include "isect/raygen.h"
#include "isect/reference.h"

namespace isect::campaign {
namespace {

constexpr std::uint64_t kStreamSweep = 0x5000;
constexpr float kUlpFloor = 0x1p-100f;

class Draw {
 public:
  explicit Draw(std::uint64_t key) : key_(key) {}
  std::uint64_t next() {
    std::uint64_t z = key_ + (++n_) * 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double unit() { return static_cast<double>(next() >> 11) * 0x1p-53; }
  double uniform(double a, double b) { return a + (b - a) * unit(); }
  glm::dvec3 unit_vector() {
    for (int k = 0; k < 64; ++k) {
      const double x = uniform(-1, 1), y = uniform(-1, 1), z = uniform(-1, 1);
      const double l2 = x * x + y * y + z * z;
      if (l2 > 1e-4 && l2 <= 1.0) {
        const double l = std::sqrt(l2);
        return {x / l, y / l, z / l};
      }
    }
    return {0, 0, 1};
  }

 private:
  std::uint64_t key_, n_ = 0;
};

double dot(const glm::dvec3& a, const glm::dvec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
glm::vec3 to_float(const glm::dvec3& v) {
  return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}
double pow10(int e) {
  double x = 1.0;
  for (int i = 0; i < std::abs(e); ++i) x *= 10.0;
  return e < 0 ? 1.0 / x : x;
}

/// A unit vector perpendicular to v (v ≠ 0).
glm::dvec3 perpendicular(Draw& d, const glm::dvec3& v) {
  const glm::dvec3 u = v / std::sqrt(dot(v, v));
  for (int k = 0; k < 64; ++k) {
    glm::dvec3 w = d.unit_vector();
    w -= u * dot(w, u);
    const double l = std::sqrt(dot(w, w));
    if (l > 1e-3) return w / l;
  }
  return std::fabs(u.x) < 0.5 ? glm::dvec3(0, -u.z, u.y) : glm::dvec3(-u.z, 0, u.x);
}

struct Case {
  Sphere sphere;
  std::vector<Ray> rays;
};

const char* const kAxes[3] = {"distance", "scale", "offset"};
const int kLo[3] = {0, -30, 0}, kHi[3] = {7, 30, 7}, kStep[3] = {1, 5, 1};

/// Sphere `block` of a row and its 64 rays.
Case make_case(std::uint64_t seed, int axis, int exponent, std::uint64_t block) {
  const std::uint64_t row = static_cast<std::uint64_t>(axis) * 1000 + static_cast<std::uint64_t>(exponent + 500);
  Draw d(gen::hash(seed, kStreamSweep + row, block));
  const double x = pow10(exponent);
  double radius = 1.0, out = 4.0;
  glm::dvec3 c(0.0);
  if (axis == 0) {
    radius = d.uniform(1.0, 2.0);
    const double cx = d.uniform(-8, 8), cy = d.uniform(-8, 8), cz = d.uniform(-8, 8);  // one draw per statement
    c = glm::dvec3(cx, cy, cz);
    out = 1.0 + x;
  } else if (axis == 1) {
    radius = x * d.uniform(1.0, 2.0);
    c = d.unit_vector() * (4.0 * radius);
  } else {
    radius = d.uniform(1.0, 2.0);
    const glm::dvec3 u = d.unit_vector();
    c = u * (x * d.uniform(1.0, 2.0));
  }
  Case k;
  k.sphere = Sphere{to_float(c), static_cast<float>(radius)};
  const glm::dvec3 cf(k.sphere.center.x, k.sphere.center.y, k.sphere.center.z);
  const double rf = k.sphere.radius;
  for (std::uint64_t i = 0; i < gen::kRaysPerPrimitive; ++i) {
    const glm::dvec3 u = d.unit_vector();
    const glm::dvec3 o = cf + u * (rf * out);
    const glm::vec3 of = to_float(o);
    const glm::dvec3 od(of.x, of.y, of.z);
    const glm::dvec3 w = perpendicular(d, cf - od);
    const glm::dvec3 target = cf + w * (rf * d.uniform(0.0, 0.95));
    Ray r;
    r.org = of;
    r.dir = to_float(target - od);
    k.rays.push_back(r);
  }
  return k;
}

}  // namespace

std::vector<SweepRow> sphere_sweep(const SweepOptions& options) {
  std::vector<const Variant*> kernels = options.kernels;
  if (kernels.empty())
    for (const Variant& v : variants())
      if (v.primitive == PrimitiveType::kSphere) kernels.push_back(&v);
  for (const Variant* v : kernels)
    if (v->primitive != PrimitiveType::kSphere)
      throw std::invalid_argument("sphere sweep: " + std::string(v->name) + " is not a sphere kernel");
  if (!isa_supported(options.isa))
    throw std::invalid_argument("sphere sweep: ISA " + std::string(isa_name(options.isa)) + " is not supported");
  const std::uint64_t blocks = (options.rays + gen::kRaysPerPrimitive - 1) / gen::kRaysPerPrimitive;
  std::vector<SweepRow> rows;
  for (int axis = 0; axis < 3; ++axis)
    for (int e = kLo[axis]; e <= kHi[axis]; e += kStep[axis]) {
      std::vector<SweepRow> part(kernels.size());
      for (std::size_t k = 0; k < kernels.size(); ++k) {
        part[k].kernel = std::string(kernels[k]->name);
        part[k].axis = kAxes[axis];
        part[k].exponent = e;
      }
      for (std::uint64_t b = 0; b < blocks; ++b) {
        const Case c = make_case(options.seed, axis, e, b);
        Scene scene;
        scene.add(c.sphere);
        RayBatch batch(c.rays.size());
        std::vector<ref::ExactSphereHit> exact;
        for (std::size_t i = 0; i < c.rays.size(); ++i) {
          batch.set(i, c.rays[i]);
          exact.push_back(ref::sphere(c.rays[i], c.sphere));
        }
        for (std::size_t k = 0; k < kernels.size(); ++k) {
          const Variant* chosen[] = {kernels[k]};
          TraceResult got;
          trace_scene(scene, batch, TraceRequest{Query::kClosest, kFieldT}, options.isa, chosen, got);
          SweepRow& row = part[k];
          for (std::size_t i = 0; i < c.rays.size(); ++i) {
            const bool kh = got.hits.status[i] == kHit, rh = exact[i].status == kHit;
            ++row.rays;
            row.reference_hits += rh;
            row.false_hits += kh && !rh;
            row.false_misses += rh && !kh;
            if (kh && rh && (exact[i].t == 0.0f || std::fabs(exact[i].t) >= kUlpFloor))
              row.ulp.add(ref::ulp_diff(got.hits.t[i], exact[i].t));
          }
        }
      }
      rows.insert(rows.end(), part.begin(), part.end());
    }
  return rows;
}

nlohmann::json sweep_to_json(const std::vector<SweepRow>& rows, const SweepOptions& options) {
  nlohmann::json out = nlohmann::json::array();
  for (const SweepRow& r : rows)
    out.push_back({{"kernel", r.kernel},
                   {"axis", r.axis},
                   {"exponent", r.exponent},
                   {"rays", r.rays},
                   {"reference_hits", r.reference_hits},
                   {"false_hits", r.false_hits},
                   {"false_misses", r.false_misses},
                   {"ulp_p50", r.ulp.quantile(0.5)},
                   {"ulp_p99", r.ulp.quantile(0.99)},
                   {"ulp_max", r.ulp.max()},
                   {"ulp_samples", r.ulp.count()}});
  return {{"format", "isect-sphere-sweep-1"},
          {"seed", options.seed},
          {"rays", options.rays},
          {"isa", std::string(isa_name(options.isa))},
          {"rows", out}};
}

}  // namespace isect::campaign
