// Kernels against the Embree oracle on multi-box scenes, every disagreement adjudicated by the exact
// reference; plus the oracle running the scalar kernels as callbacks (the speed configuration).
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "isect/dispatch.h"
#include "isect/embree/oracle.h"
#include "isect/raygen.h"
#include "isect/reference.h"

namespace isect {
namespace {

constexpr std::uint64_t kSeed = 424242;

struct Fixture {
  Scene scene;
  RayBatch rays;
};

// 48 overlapping boxes (some sharing faces, some copies) and rays of several distributions aimed
// at them.
Fixture make_fixture(std::size_t n) {
  Fixture f;
  const std::vector<Box> boxes = gen::random_boxes(kSeed, 48);
  for (const Box& b : boxes) f.scene.add(b);
  f.rays.resize(n);
  const gen::Dist dists[] = {gen::Dist::kTargeted, gen::Dist::kGrazing, gen::Dist::kAxis, gen::Dist::kInside};
  for (std::size_t i = 0; i < n; ++i) {
    const Box& b = boxes[i % boxes.size()];
    f.rays.set(i, gen::box_ray(dists[i % 4], kSeed, i, b));
  }
  return f;
}

std::set<std::int32_t> exact_hits(const Scene& s, const Ray& r) {
  std::set<std::int32_t> ids;
  for (std::size_t k = 0; k < s.boxes.size(); ++k)
    if (ref::box(r, s.boxes.items[k]).status == kHit) ids.insert(s.boxes.ids[k]);
  return ids;
}

std::map<std::uint32_t, std::set<std::int32_t>> by_ray(const TraceResult& r) {
  std::map<std::uint32_t, std::set<std::int32_t>> m;
  for (const HitRecord& h : r.all) m[h.ray].insert(h.id);
  return m;
}

TEST(EmbreeAgreement, MultiBoxAllHitsAdjudicatedByTheReference) {
  const Fixture f = make_fixture(4000);
  embree::Device device("threads=1,verbose=0");
  embree::EmbreeScene es(device, f.scene, embree::reference_callbacks());
  ASSERT_TRUE(es.unrepresentable().empty());
  for (embree::EntryPoint ep : embree::kAllEntryPoints) {
    TraceResult em;
    embree::trace(es, f.rays, TraceRequest{Query::kAll, kFieldT | kFieldId}, ep, em);
    const auto em_hits = by_ray(em);
    for (const char* name : {"box.slab", "box.slab_robust"}) {
      const Variant* chosen[] = {find_variant(name)};
      TraceResult k;
      trace_scene(f.scene, f.rays, TraceRequest{Query::kAll, kFieldT | kFieldId}, best_isa(), chosen, k);
      const auto k_hits = by_ray(k);
      std::size_t disagree = 0, ref_with_kernel = 0, ref_with_embree = 0;
      for (std::uint32_t i = 0; i < f.rays.size(); ++i) {
        const auto a = k_hits.count(i) ? k_hits.at(i) : std::set<std::int32_t>{};
        const auto b = em_hits.count(i) ? em_hits.at(i) : std::set<std::int32_t>{};
        if (a == b) continue;
        ++disagree;
        const auto exact = exact_hits(f.scene, f.rays.get(i));
        if (exact == a) ++ref_with_kernel;
        if (exact == b) ++ref_with_embree;
        // The oracle runs the exact reference inside Embree: it must agree with it.
        ASSERT_EQ(b, exact) << "Embree entry point " << embree::entry_point_name(ep) << " ray " << i << " seed " << kSeed;
        if (std::string(name) == "box.slab_robust")
          for (std::int32_t id : exact) ASSERT_TRUE(a.count(id)) << "robust kernel missed box " << id << " ray " << i;
      }
      std::printf("%s vs Embree %s: %zu of %zu rays disagree (reference sides with kernel %zu, with Embree %zu)\n",
                  name, std::string(embree::entry_point_name(ep)).c_str(), disagree, f.rays.size(), ref_with_kernel,
                  ref_with_embree);
    }
  }
}

TEST(EmbreeAgreement, ClosestHitsAgreeWithTheRobustKernel) {
  const Fixture f = make_fixture(4000);
  embree::Device device("threads=1,verbose=0");
  embree::EmbreeScene es(device, f.scene, embree::reference_callbacks());
  const Variant* chosen[] = {find_variant("box.slab_robust")};
  TraceResult k, em;
  trace_scene(f.scene, f.rays, TraceRequest{Query::kClosest, kFieldT | kFieldId}, best_isa(), chosen, k);
  embree::trace(es, f.rays, TraceRequest{Query::kClosest, kFieldT | kFieldId}, embree::EntryPoint::k16, em);
  std::size_t same_id = 0, hits = 0;
  for (std::size_t i = 0; i < f.rays.size(); ++i) {
    if (em.hits.status[i] != kHit) continue;
    ++hits;
    ASSERT_EQ(k.hits.status[i], kHit) << "ray " << i << " seed " << kSeed;
    // The kernel's t is at most its contract's 4 ulps from the reference t Embree reports, and it
    // can only be earlier-or-equal box-wise: it never misses a box.
    ASSERT_LE(k.hits.t[i], em.hits.t[i] + std::fabs(em.hits.t[i]) * 8 * 0x1p-24f + 0x1p-125f) << "ray " << i;
    same_id += k.hits.id[i] == em.hits.id[i];
  }
  EXPECT_GT(hits, f.rays.size() / 4);
  std::printf("closest: %zu Embree hits, same primitive id for %zu\n", hits, same_id);
}

TEST(EmbreeAgreement, OracleWithKernelCallbacksMatchesTheKernel) {
  const Fixture f = make_fixture(2000);
  embree::Device device("threads=1,verbose=0");
  for (bool robust : {false, true}) {
    embree::EmbreeScene es(device, f.scene, robust ? embree::robust_kernel_callbacks() : embree::kernel_callbacks());
    const Variant* chosen[] = {find_variant(robust ? "box.slab_robust" : "box.slab")};
    TraceResult k, em;
    trace_scene(f.scene, f.rays, TraceRequest{Query::kAll, kFieldT | kFieldId}, Isa::kScalar, chosen, k);
    embree::trace(es, f.rays, TraceRequest{Query::kAll, kFieldT | kFieldId}, embree::EntryPoint::k8, em);
    const auto a = by_ray(k), b = by_ray(em);
    std::size_t differ = 0;
    for (std::uint32_t i = 0; i < f.rays.size(); ++i) {
      const auto x = a.count(i) ? a.at(i) : std::set<std::int32_t>{};
      const auto y = b.count(i) ? b.at(i) : std::set<std::int32_t>{};
      differ += x != y;
    }
    EXPECT_EQ(differ, 0u) << (robust ? "robust" : "fast") << " seed " << kSeed;
  }
}

}  // namespace
}  // namespace isect
