// The kernels under FTZ/DAZ (which Embree recommends): same bits where nothing is subnormal, and
// box.slab_robust / obb.slab_robust keep their never-miss promise (docs/semantics.md).
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

#include "isect/campaign/fuzz.h"
#include "isect/dispatch.h"
#include "isect/embree/ftz.h"

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 31337;

TEST(FtzDaz, NoSubnormalsNoDifference) {
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  Scene s;
  for (int k = 0; k < 6; ++k) {
    glm::vec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
    s.add(Box{glm::min(a, b), glm::max(a, b)});
  }
  s.add(Obb{{0.5f, 0, 0}, {1, 0.5f, 2}, glm::mat3(1.0f)});
  s.add(Grid{{-2, -2, -2}, {2, 2, 2}, {5, 4, 3}});
  RayBatch rays(2000);
  for (std::size_t i = 0; i < rays.size(); ++i)
    rays.set(i, Ray{{u(rng) * 2, u(rng) * 2, u(rng) * 2}, {u(rng), u(rng), u(rng)}, 0, kMaxFloat});
  for (const Variant& v : variants()) {
    if (v.family != "box") continue;  // the scene holds box-family primitives only
    const Variant* chosen[] = {&v};
    for (Isa isa : kAllIsas) {
      if (!isa_supported(isa)) continue;
      for (Query q : {Query::kClosest, Query::kAll}) {
        const TraceRequest req{q, kAllFields};
        TraceResult plain, flushed;
        trace_scene(s, rays, req, isa, chosen, plain);
        {
          embree::ScopedFtzDaz ftz;
          ASSERT_TRUE(embree::ftz_daz_enabled());
          trace_scene(s, rays, req, isa, chosen, flushed);
        }
        SCOPED_TRACE(std::string(v.name) + " " + std::string(isa_name(isa)) + " seed " + std::to_string(kSeed));
        ASSERT_EQ(plain.hits.status, flushed.hits.status);
        ASSERT_EQ(plain.hits.t.size(), flushed.hits.t.size());
        if (!plain.hits.t.empty())  // memcmp on null (no t array for all-hits) is undefined
          ASSERT_EQ(0, std::memcmp(plain.hits.t.data(), flushed.hits.t.data(), plain.hits.t.size() * 4));
        ASSERT_EQ(plain.all.size(), flushed.all.size());
        for (std::size_t k = 0; k < plain.all.size(); ++k)
          ASSERT_EQ(0, std::memcmp(&plain.all[k], &flushed.all[k], sizeof(HitRecord)));
      }
    }
  }
}

// One thread, so the whole campaign runs in the thread whose MXCSR the scope sets.
TEST(FtzDaz, RobustBoxStillNeverMisses) {
  campaign::FuzzOptions o;
  o.rays = 20000;
  o.seed = kSeed;
  o.threads = 1;
  o.embree = false;
  o.kernels = {find_variant("box.slab_robust"), find_variant("obb.slab_robust")};
  embree::ScopedFtzDaz ftz;
  const campaign::FuzzReport r = campaign::run_fuzz(o);
  for (const campaign::CellResult& c : r.cells) {
    EXPECT_EQ(c.false_misses, 0u) << c.kernel << " " << c.isa << " " << c.dist << " seed " << kSeed;
    for (const auto& [idx, what] : c.first_failures)
      if (what.find("false miss") != std::string::npos) std::printf("case %llu: %s\n", (unsigned long long)idx, what.c_str());
  }
}

}  // namespace
}  // namespace isect
