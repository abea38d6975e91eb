// tests/shape_test_support.h — what the shape tests (cone, cylinder, ellipsoid, quadric, planar)
// share: one kernel traced on a one-primitive scene, the scene JSON's error message, and the loops
// that check a shape on the ray distributions (identical bits at every ISA; Embree with the exact
// reference as its callback).
#pragma once

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <span>
#include <string>

#include "isect/dispatch.h"
#include "isect/embree/oracle.h"
#include "isect/io/describe.h"
#include "isect/io/error.h"
#include "isect/io/scene_json.h"
#include "isect/raygen.h"

namespace isect::testing {

inline constexpr float kNaN = __builtin_nanf("");

/// The registered variant of that name (a failed expectation, and a crash, when there is none).
inline const Variant& variant(const char* name) {
  const Variant* v = find_variant(name);
  EXPECT_NE(v, nullptr) << name;
  return *v;
}

template <class P>
Scene scene_of(const P& p) {
  Scene s;
  s.add(p);
  return s;
}

/// A batch of the one ray r.
inline RayBatch one(const Ray& r) {
  RayBatch b(1);
  b.set(0, r);
  return b;
}

/// The trace of `rays` through `s` with the one kernel named `kernel` at `isa`.
inline TraceResult trace(const char* kernel, const Scene& s, const RayBatch& rays, Query q, Fields f,
                         Isa isa = Isa::kScalar) {
  const Variant* chosen[] = {&variant(kernel)};
  TraceResult out;
  trace_scene(s, rays, TraceRequest{q, f}, isa, chosen, out);
  return out;
}

/// The message parse_scene_json throws for `text` (read as "s.json"), or "no error".
inline std::string json_error(const std::string& text) {
  try {
    io::parse_scene_json(text, "s.json");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

/// What the identical-bits check of a shape compares and prints besides the status of every ray
/// and the closest hit's t, u, v and normal bits.
struct IsaCheck {
  std::uint64_t blocks = 0;        ///< primitives per distribution
  std::size_t rays = 0;            ///< rays per primitive
  bool records = true;             ///< the all query's records byte for byte, and the closest hit's sub
  bool report_skipped = false;     ///< a "[ SKIPPED ]" line for each ISA this CPU does not support
  bool status_names_prim = true;   ///< the primitive in the status message
  bool t_names_case = false;       ///< kernel, ISA, distribution, seed, ray and primitive in the t message
};

/// Every query of each of `kernels` at every supported ISA gives the scalar trace's bits, on
/// `check.blocks` primitives prim_for(d, seed, block) of every distribution d with `check.rays`
/// rays ray_for(d, seed, block · kRaysPerPrimitive + i, prim) each. Stops at the first failure.
template <class PrimFor, class RayFor>
void expect_identical_bits_at_every_isa(std::span<const char* const> kernels, std::uint64_t seed, const IsaCheck& check,
                                        PrimFor prim_for, RayFor ray_for) {
  const std::size_t n = check.rays;
  for (const char* kernel : kernels) {
    for (gen::Dist d : gen::kAllDists) {
      for (std::uint64_t block = 0; block < check.blocks; ++block) {
        const auto prim = prim_for(d, seed, block);
        RayBatch rays(n);
        for (std::size_t i = 0; i < n; ++i) rays.set(i, ray_for(d, seed, block * gen::kRaysPerPrimitive + i, prim));
        const Scene s = scene_of(prim);
        for (Query q : {Query::kClosest, Query::kAll, Query::kCount, Query::kAny}) {
          const Fields f = q == Query::kClosest || q == Query::kAll ? kAllFields : 0;
          const TraceResult base = trace(kernel, s, rays, q, f);
          for (Isa isa : kAllIsas) {
            if (!isa_supported(isa)) {
              if (check.report_skipped)
                std::printf("[ SKIPPED ] %s not supported on this CPU\n", std::string(isa_name(isa)).c_str());
              continue;
            }
            if (isa == Isa::kScalar) continue;
            const TraceResult got = trace(kernel, s, rays, q, f, isa);
            ASSERT_EQ(got.all.size(), base.all.size()) << kernel << " " << gen::dist_name(d) << " seed " << seed;
            if (check.records)
              for (std::size_t k = 0; k < got.all.size(); ++k)
                ASSERT_EQ(std::memcmp(&got.all[k], &base.all[k], sizeof(HitRecord)), 0)
                    << kernel << " " << isa_name(isa) << " " << gen::dist_name(d) << " seed " << seed;
            for (std::size_t i = 0; i < n; ++i) {
              ASSERT_EQ(got.hits.status[i], base.hits.status[i])
                  << kernel << " " << isa_name(isa) << " " << io::describe(rays.get(i))
                  << (check.status_names_prim ? " " + io::describe(prim) : std::string());
              if (q == Query::kClosest) {
                ASSERT_EQ(std::bit_cast<std::uint32_t>(got.hits.t[i]), std::bit_cast<std::uint32_t>(base.hits.t[i]))
                    << (check.t_names_case ? std::string(kernel) + " " + std::string(isa_name(isa)) + " " +
                                                 std::string(gen::dist_name(d)) + " seed " + std::to_string(seed) + ": " +
                                                 io::describe(rays.get(i)) + " vs " + io::describe(prim)
                                           : std::string());
                if (check.records) ASSERT_EQ(got.hits.sub[i], base.hits.sub[i]);
                ASSERT_EQ(std::bit_cast<std::uint32_t>(got.hits.u[i]), std::bit_cast<std::uint32_t>(base.hits.u[i]));
                ASSERT_EQ(std::bit_cast<std::uint32_t>(got.hits.v[i]), std::bit_cast<std::uint32_t>(base.hits.v[i]));
                for (int a = 0; a < 3; ++a)
                  ASSERT_EQ(std::bit_cast<std::uint32_t>(got.hits.ng[a][i]), std::bit_cast<std::uint32_t>(base.hits.ng[a][i]));
              }
              if (q == Query::kCount) ASSERT_EQ(got.hits.count[i], base.hits.count[i]);
            }
          }
        }
      }
    }
  }
}

/// With the exact reference as its callback Embree reports exactly the reference's closest hits
/// (same status, same t bits) on `prims` primitives prim_for(d, seed, p) of every distribution d,
/// 64 rays ray_for(d, seed, p · kRaysPerPrimitive + k, prim) each, through entry point p mod 5.
/// Passed over: a primitive Embree cannot represent, a ray with a component beyond 1.844e18, and a
/// hit beyond the bounds padding along a direction component smaller than Embree's minimum.
template <class PrimFor, class RayFor, class Exact>
void expect_embree_agrees_with_the_exact_reference(std::uint64_t seed, std::uint64_t prims, PrimFor prim_for, RayFor ray_for,
                                                   Exact exact) {
  embree::Device device("threads=1,verbose=0");
  for (gen::Dist d : gen::kAllDists) {
    for (std::uint64_t p = 0; p < prims; ++p) {
      const auto prim = prim_for(d, seed, p);
      const Scene scene = scene_of(prim);
      const embree::EmbreeScene es(device, scene, embree::reference_callbacks());
      if (!es.unrepresentable().empty()) continue;
      const std::size_t n = 64;
      RayBatch rays(n);
      for (std::size_t k = 0; k < n; ++k) rays.set(k, ray_for(d, seed, p * gen::kRaysPerPrimitive + k, prim));
      TraceResult got;
      embree::trace(es, rays, {Query::kClosest, kFieldT | kFieldId}, embree::kAllEntryPoints[p % 5], got);
      for (std::size_t i = 0; i < n; ++i) {
        const Ray r = rays.get(i);
        bool drifts = false, large = false;
        for (int a = 0; a < 3; ++a) {
          large |= !(std::fabs(r.org[a]) <= 1.844e18f && std::fabs(r.dir[a]) <= 1.844e18f);
          drifts |= std::fabs(r.dir[a]) < embree::kEmbreeMinDirection;
        }
        const auto x = exact(r, prim);
        if (large || (drifts && x.status == kHit && x.t > embree::kBoundsPaddingAbs / (2.0f * embree::kEmbreeMinDirection)))
          continue;
        ASSERT_EQ(got.hits.status[i], x.status) << gen::dist_name(d) << " seed " << seed << ": " << io::describe(r) << " vs "
                                                << io::describe(prim);
        if (x.status == kHit) ASSERT_EQ(got.hits.t[i], x.t);
      }
    }
  }
}

}  // namespace isect::testing
