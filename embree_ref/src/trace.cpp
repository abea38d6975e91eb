// Tracing through Embree: the user-geometry callbacks (packets of any N, valid mask honoured), the
// all-hits intersection filter, the filters of the native triangle, quad and sphere geometry, and the five
// entry points (rtcIntersect1/4/8/16/1M, rtcOccluded…).
//
// A ray of the batch becomes one or two Embree rays ("jobs"): Embree segments start at 0, so a ray
// with tnear < 0 is split at t = 0 into its forward part and its reversed part (direction negated,
// which is exact, parameter s = −t). The Embree ray id is the job index; callbacks find the job,
// and through it the original isect::Ray, from that id, never from the lane (Embree's 1M streams
// and single-ray fallbacks repack rays). Per-ray state (best hit, occlusion) lives beside the
// batch, so both halves of a split ray share it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include "isect/quadric/planar_common.h"
#include "oracle_impl.h"

namespace isect::embree {
namespace {

constexpr float kNegInf = -std::numeric_limits<float>::infinity();

struct Job {
  std::uint32_t ray = 0;
  bool backward = false;
};

struct Best {
  bool hit = false;
  UserHit h;
  std::int32_t id = -1, sub = -1;
  unsigned geom = RTC_INVALID_GEOMETRY_ID, prim = RTC_INVALID_GEOMETRY_ID;
};

enum class Mode { kClosest, kAny, kAll };

struct Pending {
  UserHit h;
  std::int32_t id = -1, sub = -1;
  unsigned job = 0;
};

// Embree hands the context pointer given to the query unchanged to every callback
// (rtcInitIntersectContext(3)), so the per-query state rides behind it.
struct QueryContext {
  RTCIntersectContext rtc;
  const EmbreeScene::Impl* impl;
  const std::vector<Ray>* rays;
  const std::vector<Job>* jobs;
  Mode mode;
  std::vector<Best>* best;
  std::vector<std::uint8_t>* occluded;
  std::vector<HitRecord>* records;
  TraceStats* stats;
  std::string* error;  ///< first failure inside a callback (callbacks must not throw into Embree)
  Pending pending[16];
};
static_assert(std::is_standard_layout_v<QueryContext>);

void fail(const QueryContext* ctx, const std::string& what) {
  if (ctx->error->empty()) *ctx->error = what;
}

bool before(const UserHit& h, std::int32_t id, std::int32_t sub, const Best& b) {
  if (!b.hit) return true;
  return std::tie(h.t, id, sub) < std::tie(b.h.t, b.id, b.sub);
}

void write_hit(RTCHitN* hit, unsigned n, unsigned i, const UserHit& h, unsigned geom, unsigned prim,
               const RTCIntersectContext* context) {
  RTCHitN_Ng_x(hit, n, i) = h.ng.x;
  RTCHitN_Ng_y(hit, n, i) = h.ng.y;
  RTCHitN_Ng_z(hit, n, i) = h.ng.z;
  RTCHitN_u(hit, n, i) = h.u;
  RTCHitN_v(hit, n, i) = h.v;
  RTCHitN_primID(hit, n, i) = prim;
  RTCHitN_geomID(hit, n, i) = geom;
  RTCHitN_instID(hit, n, i, 0) = context->instID[0];
}

// Closest-hit commit: the interval is closed, so a hit at exactly the current best t is taken when
// its (id, sub) is smaller — the library's tie rule, independent of Embree's visiting order.
// Embree's packet paths (4/8/16, 1M) skip a BVH node whose entry equals tfar, and padded bounds do
// not help when the ray meets a face at exactly its end (a zero coordinate gains no relative
// padding): the Embree segment is widened by 2^-20 relative at both ends. The callbacks still
// accept only the exact segment, so widening only adds callback invocations.
float widen_up(float t) { return t + (std::fabs(t) * 0x1p-20f + 0x1p-126f); }
float widen_down(float t) {
  const float w = t - std::fabs(t) * 0x1p-20f;
  return w > 0.0f ? w : 0.0f;
}

void commit(QueryContext* ctx, const RTCIntersectFunctionNArguments* args, RTCRayN* ray, RTCHitN* hit,
            unsigned i, const Job& job, const UserHit& h, std::int32_t id, std::int32_t sub) {
  Best& b = (*ctx->best)[job.ray];
  if (!before(h, id, sub, b)) return;
  b.hit = true;
  b.h = h;
  b.id = id;
  b.sub = sub;
  b.geom = args->geomID;
  b.prim = args->primID;
  // Forward part: Embree's tfar becomes the hit t, so it culls what lies beyond. The reversed
  // part keeps its whole segment: s = −t is searched for its largest value, which Embree cannot cull.
  if (!job.backward) RTCRayN_tfar(ray, args->N, i) = widen_up(h.t > 0.0f ? h.t : 0.0f);
  write_hit(hit, args->N, i, h, args->geomID, args->primID, args->context);
}

}  // namespace

void intersect_fn(const RTCIntersectFunctionNArguments* args) {
  auto* ctx = reinterpret_cast<QueryContext*>(args->context);
  try {
    const auto* gd = static_cast<const GeomData*>(args->geometryUserPtr);
    const EmbreeScene::Impl& im = *gd->impl;
    const unsigned n = args->N;
    if (n == 0 || n > 16) return fail(ctx, "intersect callback: unexpected packet size " + std::to_string(n));
    ++ctx->stats->calls_by_width[n];
    const PrimitiveRef p = im.primitive(gd->type, args->primID);
    if (p.skip) return;
    const PrimitiveFn fn = im.fn(gd->type);
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, n);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, n);
    int filter_valid[16] = {};
    bool any_pending = false;
    for (unsigned i = 0; i < n; ++i) {
      if (args->valid[i] == 0) continue;
      ++ctx->stats->active_lanes;
      const unsigned job_index = RTCRayN_id(ray, n, i);
      const Job& job = (*ctx->jobs)[job_index];
      const Ray& r = (*ctx->rays)[job.ray];
      UserHit h;
      if (!fn(r, p.ptr, h)) continue;
      if (!(h.t >= r.tnear && h.t <= r.tfar)) continue;
      const std::int32_t sub = h.sub >= 0 ? h.sub : p.sub;
      if (ctx->mode == Mode::kAll) {
        ctx->pending[i] = Pending{h, p.id, sub, job_index};
        filter_valid[i] = -1;
        any_pending = true;
      } else {
        commit(ctx, args, ray, hit, i, job, h, p.id, sub);
      }
    }
    if (!any_pending) return;

    // Every candidate of this packet goes through the geometry's intersection filter at once, with
    // the hit distance in tfar as the filter expects (rtcSetGeometryIntersectFilterFunction(3)).
    alignas(64) unsigned hit_storage[16 * 8] = {};
    RTCHitN* candidates = reinterpret_cast<RTCHitN*>(hit_storage);
    bool candidate[16] = {};
    float saved_tfar[16] = {};
    for (unsigned i = 0; i < n; ++i) {
      if (!filter_valid[i]) continue;
      const Pending& pd = ctx->pending[i];
      candidate[i] = true;
      write_hit(candidates, n, i, pd.h, args->geomID, args->primID, args->context);
      saved_tfar[i] = RTCRayN_tfar(ray, n, i);
      RTCRayN_tfar(ray, n, i) = (*ctx->jobs)[pd.job].backward ? -pd.h.t : pd.h.t;
    }
    RTCFilterFunctionNArguments fargs{filter_valid, args->geometryUserPtr, args->context, ray, candidates, n};
    ++ctx->stats->filter_calls;
    rtcFilterIntersection(args, &fargs);
    for (unsigned i = 0; i < n; ++i) {
      if (!candidate[i]) continue;
      RTCRayN_tfar(ray, n, i) = saved_tfar[i];
      // Only a hit the filter kept may update the ray (rtcFilterIntersection(3)).
      if (filter_valid[i] == -1) {
        const Pending& pd = ctx->pending[i];
        commit(ctx, args, ray, hit, i, (*ctx->jobs)[pd.job], pd.h, pd.id, pd.sub);
      }
    }
  } catch (const std::exception& e) {
    fail(ctx, std::string("intersect callback: ") + e.what());
  }
}


void occluded_fn(const RTCOccludedFunctionNArguments* args) {
  auto* ctx = reinterpret_cast<QueryContext*>(args->context);
  try {
    const auto* gd = static_cast<const GeomData*>(args->geometryUserPtr);
    const EmbreeScene::Impl& im = *gd->impl;
    const unsigned n = args->N;
    if (n == 0 || n > 16) return fail(ctx, "occluded callback: unexpected packet size " + std::to_string(n));
    ++ctx->stats->calls_by_width[n];
    const PrimitiveRef p = im.primitive(gd->type, args->primID);
    if (p.skip) return;
    const PrimitiveFn fn = im.fn(gd->type);
    for (unsigned i = 0; i < n; ++i) {
      if (args->valid[i] == 0) continue;
      ++ctx->stats->active_lanes;
      const Job& job = (*ctx->jobs)[RTCRayN_id(args->ray, n, i)];
      const Ray& r = (*ctx->rays)[job.ray];
      UserHit h;
      if (!fn(r, p.ptr, h) || !(h.t >= r.tnear && h.t <= r.tfar)) continue;
      (*ctx->occluded)[job.ray] = 1;
      RTCRayN_tfar(args->ray, n, i) = kNegInf;  // Embree's "occluded" mark
    }
  } catch (const std::exception& e) {
    fail(ctx, std::string("occluded callback: ") + e.what());
  }
}

// The all-hits filter: records every hit it is shown and rejects it, so traversal goes on.
void record_filter_fn(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const QueryContext*>(args->context);
  const EmbreeScene::Impl& im = *ctx->impl;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned job_index = RTCRayN_id(args->ray, args->N, i);
    const Pending& pd = ctx->pending[i];
    PrimitiveType type;
    if (pd.job != job_index || !im.type_of(RTCHitN_geomID(args->hit, args->N, i), type)) {
      fail(ctx, "intersection filter: lane " + std::to_string(i) + " does not match the candidate it was given");
      args->valid[i] = 0;
      continue;
    }
    const PrimitiveRef p = im.primitive(type, RTCHitN_primID(args->hit, args->N, i));
    HitRecord rec;
    rec.ray = (*ctx->jobs)[job_index].ray;
    rec.id = p.id;
    rec.sub = pd.sub;  // the callback's part (UserHit::sub) or the primitive's own
    rec.t = pd.h.t;
    rec.t_exit = pd.h.t_exit;
    rec.ng = glm::vec3(RTCHitN_Ng_x(args->hit, args->N, i), RTCHitN_Ng_y(args->hit, args->N, i),
                       RTCHitN_Ng_z(args->hit, args->N, i));
    rec.u = RTCHitN_u(args->hit, args->N, i);
    rec.v = RTCHitN_v(args->hit, args->N, i);
    ctx->records->push_back(rec);
    args->valid[i] = 0;
  }
}

namespace {

// A native triangle or quad hit in the library's terms: t in the original ray's parameter, Embree's
// Ng, u, v (quad halves mapped to quad (u, v)) and the primitive's id and sub.
struct NativeHit {
  UserHit h;
  std::int32_t id = -1, sub = -1;
};

NativeHit native_hit(const GeomData& gd, const RTCFilterFunctionNArguments* args, unsigned i, float t) {
  const EmbreeScene::Impl& im = *gd.impl;
  const unsigned n = args->N;
  NativeHit c;
  c.h.t = c.h.t_exit = t;
  c.h.ng = glm::vec3(RTCHitN_Ng_x(args->hit, n, i), RTCHitN_Ng_y(args->hit, n, i), RTCHitN_Ng_z(args->hit, n, i));
  c.h.u = RTCHitN_u(args->hit, n, i);
  c.h.v = RTCHitN_v(args->hit, n, i);
  unsigned prim = RTCHitN_primID(args->hit, n, i);
  if (gd.quad_halves) {
    // The triangle quad_half(q, 1) = (v2, v3, v1) has barycentrics (u', v') of v3 and v1; the quad's
    // (u, v) is (1 − u', 1 − v') there, as Embree's quad geometry computes it.
    const QuadHalf& qh = im.quad_halves[prim];
    prim = qh.quad;
    if (qh.half == 1) {
      c.h.u = 1.0f - c.h.u;
      c.h.v = 1.0f - c.h.v;
    }
  }
  const PrimitiveRef p = im.primitive(gd.type, prim);
  c.id = p.id;
  c.sub = p.sub;
  if (gd.type == PrimitiveType::kDisk) {
    // Embree's oriented-disc Ng is the normal as given; the library reports n/|n| (computed as
    // the kernels do, in double, rounded once) and no (u, v).
    float un[3], b1[3], b2[3];
    planar_detail::frame(static_cast<const Disk*>(p.ptr)->normal, un, b1, b2);
    c.h.ng = glm::vec3(un[0], un[1], un[2]);
  }
  return c;
}

/// Embree's sphere hits carry Ng = p − c (not normalized) and u = v = 0. The library reports the
/// unit outward normal and the root as sub (0 entering, 1 exiting): Ng is normalized (in double,
/// rounded once) and the root read from the side the ray crosses, Ng·dir > 0 exiting; a tangent
/// hit (Ng·dir = 0) is root 0, as in the library.
void sphere_root(NativeHit& c, const Ray& r) {
  const double nx = c.h.ng.x, ny = c.h.ng.y, nz = c.h.ng.z;
  const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
  const double side = nx * canonical_dir(r.dir.x) + ny * canonical_dir(r.dir.y) + nz * canonical_dir(r.dir.z);
  c.sub = side > 0.0 ? 1 : 0;
  if (len > 0.0 && std::isfinite(len))
    c.h.ng = glm::vec3(static_cast<float>(nx / len), static_cast<float>(ny / len), static_cast<float>(nz / len));
}

}  // namespace

// Embree calls this with every hit its own triangle, quad or sphere test found, the hit distance in the
// ray's tfar (rtcSetGeometryIntersectFilterFunction(3)). The Embree segment is widened and its
// parameter is reversed for the backward part, so the closed segment of the original ray is applied
// here. An accepted hit keeps the tfar written here (Embree restores tfar only for rejected ones).
void native_filter_fn(const RTCFilterFunctionNArguments* args) {
  auto* ctx = reinterpret_cast<QueryContext*>(args->context);
  const unsigned n = args->N;
  try {
    const auto* gd = static_cast<const GeomData*>(args->geometryUserPtr);
    for (unsigned i = 0; i < n; ++i) {
      if (args->valid[i] != -1) continue;
      ++ctx->stats->native_candidates;
      const Job& job = (*ctx->jobs)[RTCRayN_id(args->ray, n, i)];
      const Ray& r = (*ctx->rays)[job.ray];
      const float s = RTCRayN_tfar(args->ray, n, i);
      const float t = job.backward ? 0.0f - s : s;  // s = +0 gives t = +0
      if (!(t >= r.tnear && t <= r.tfar)) {
        args->valid[i] = 0;
        continue;
      }
      NativeHit c = native_hit(*gd, args, i, t);
      if (gd->type == PrimitiveType::kSphere) sphere_root(c, r);
      if (ctx->mode == Mode::kAll) {
        ctx->records->push_back(HitRecord{job.ray, c.id, c.sub, t, t, c.h.ng, c.h.u, c.h.v});
        args->valid[i] = 0;
        continue;
      }
      Best& b = (*ctx->best)[job.ray];
      if (!before(c.h, c.id, c.sub, b)) {
        args->valid[i] = 0;
        continue;
      }
      b.hit = true;
      b.h = c.h;
      b.id = c.id;
      b.sub = c.sub;
      b.geom = RTCHitN_geomID(args->hit, n, i);
      b.prim = RTCHitN_primID(args->hit, n, i);
      // The reversed part looks for the largest s, which Embree cannot cull: it keeps its segment.
      if (job.backward) args->valid[i] = 0;
      else RTCRayN_tfar(args->ray, n, i) = widen_up(t > 0.0f ? t : 0.0f);
    }
  } catch (const std::exception& e) {
    for (unsigned i = 0; i < n; ++i) args->valid[i] = 0;
    fail(ctx, std::string("native intersection filter: ") + e.what());
  }
}

void native_occluded_filter_fn(const RTCFilterFunctionNArguments* args) {
  auto* ctx = reinterpret_cast<QueryContext*>(args->context);
  const unsigned n = args->N;
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    ++ctx->stats->native_candidates;
    const Job& job = (*ctx->jobs)[RTCRayN_id(args->ray, n, i)];
    const Ray& r = (*ctx->rays)[job.ray];
    const float s = RTCRayN_tfar(args->ray, n, i);
    const float t = job.backward ? 0.0f - s : s;
    if (t >= r.tnear && t <= r.tfar) (*ctx->occluded)[job.ray] = 1;  // accepted: Embree marks tfar = −inf
    else args->valid[i] = 0;
  }
}

namespace {

struct EmbreeRay {
  float org[3], dir[3], tnear, tfar;
};

// The Embree ray of a job. Directions are canonical (subnormal components as signed zeros) so that
// Embree culls along the same line the callbacks intersect.
EmbreeRay embree_ray(const Ray& r, bool backward) {
  EmbreeRay e;
  for (int a = 0; a < 3; ++a) {
    e.org[a] = r.org[a];
    const float d = canonical_dir(r.dir[a]);
    e.dir[a] = backward ? -d : d;
  }
  if (!backward) {
    e.tnear = widen_down(r.tnear > 0.0f ? r.tnear : 0.0f);
    e.tfar = widen_up(r.tfar);
  } else {
    e.tnear = widen_down(r.tfar < 0.0f ? -r.tfar : 0.0f);
    e.tfar = widen_up(-r.tnear);
  }
  return e;
}

void put_ray(RTCRayN* ray, unsigned n, unsigned i, const EmbreeRay& e, unsigned id) {
  RTCRayN_org_x(ray, n, i) = e.org[0];
  RTCRayN_org_y(ray, n, i) = e.org[1];
  RTCRayN_org_z(ray, n, i) = e.org[2];
  RTCRayN_tnear(ray, n, i) = e.tnear;
  RTCRayN_dir_x(ray, n, i) = e.dir[0];
  RTCRayN_dir_y(ray, n, i) = e.dir[1];
  RTCRayN_dir_z(ray, n, i) = e.dir[2];
  RTCRayN_time(ray, n, i) = 0.0f;
  RTCRayN_tfar(ray, n, i) = e.tfar;
  RTCRayN_mask(ray, n, i) = ~0u;
  RTCRayN_id(ray, n, i) = id;
  RTCRayN_flags(ray, n, i) = 0;
}

void put_no_hit(RTCHitN* hit, unsigned n, unsigned i) {
  RTCHitN_Ng_x(hit, n, i) = RTCHitN_Ng_y(hit, n, i) = RTCHitN_Ng_z(hit, n, i) = 0.0f;
  RTCHitN_u(hit, n, i) = RTCHitN_v(hit, n, i) = 0.0f;
  RTCHitN_primID(hit, n, i) = RTCHitN_geomID(hit, n, i) = RTC_INVALID_GEOMETRY_ID;
  RTCHitN_instID(hit, n, i, 0) = RTC_INVALID_GEOMETRY_ID;
}

/// What Embree handed back for one job.
struct JobOut {
  float tfar = 0.0f;
  unsigned geom = RTC_INVALID_GEOMETRY_ID, prim = RTC_INVALID_GEOMETRY_ID;
};

template <int K, class Packet, class Fn>
void intersect_packets(QueryContext& ctx, RTCScene scene, const std::vector<EmbreeRay>& er, Fn fn,
                       std::vector<JobOut>& out) {
  for (std::size_t base = 0; base < er.size(); base += K) {
    Packet pk{};
    alignas(4 * K) int valid[K];  // Embree reads the mask with aligned loads (rtcIntersect4/8/16)
    auto* rh = reinterpret_cast<RTCRayHitN*>(&pk);
    RTCRayN* ray = RTCRayHitN_RayN(rh, K);
    RTCHitN* hit = RTCRayHitN_HitN(rh, K);
    for (unsigned i = 0; i < K; ++i) {
      const std::size_t j = base + i;
      valid[i] = j < er.size() ? -1 : 0;
      // Inactive tail lanes still get a well-formed, empty segment.
      put_ray(ray, K, i, j < er.size() ? er[j] : EmbreeRay{{0, 0, 0}, {0, 0, 1}, 1.0f, 0.0f}, static_cast<unsigned>(j));
      put_no_hit(hit, K, i);
    }
    fn(valid, scene, &ctx.rtc, &pk);
    for (unsigned i = 0; i < K && base + i < er.size(); ++i)
      out[base + i] = JobOut{RTCRayN_tfar(ray, K, i), RTCHitN_geomID(hit, K, i), RTCHitN_primID(hit, K, i)};
  }
}

template <int K, class Packet, class Fn>
void occluded_packets(QueryContext& ctx, RTCScene scene, const std::vector<EmbreeRay>& er, Fn fn,
                      std::vector<JobOut>& out) {
  for (std::size_t base = 0; base < er.size(); base += K) {
    Packet pk{};
    alignas(4 * K) int valid[K];  // Embree reads the mask with aligned loads (rtcIntersect4/8/16)
    RTCRayN* ray = reinterpret_cast<RTCRayN*>(&pk);
    for (unsigned i = 0; i < K; ++i) {
      const std::size_t j = base + i;
      valid[i] = j < er.size() ? -1 : 0;
      put_ray(ray, K, i, j < er.size() ? er[j] : EmbreeRay{{0, 0, 0}, {0, 0, 1}, 1.0f, 0.0f}, static_cast<unsigned>(j));
    }
    fn(valid, scene, &ctx.rtc, &pk);
    for (unsigned i = 0; i < K && base + i < er.size(); ++i) out[base + i].tfar = RTCRayN_tfar(ray, K, i);
  }
}

void run_intersect(QueryContext& ctx, RTCScene scene, EntryPoint entry, const std::vector<EmbreeRay>& er,
                   std::vector<JobOut>& out) {
  switch (entry) {
    case EntryPoint::k1:
      intersect_packets<1, RTCRayHit>(ctx, scene, er,
          [](const int*, RTCScene s, RTCIntersectContext* c, RTCRayHit* p) { rtcIntersect1(s, c, p); }, out);
      return;
    case EntryPoint::k4:
      intersect_packets<4, RTCRayHit4>(ctx, scene, er, rtcIntersect4, out);
      return;
    case EntryPoint::k8:
      intersect_packets<8, RTCRayHit8>(ctx, scene, er, rtcIntersect8, out);
      return;
    case EntryPoint::k16:
      intersect_packets<16, RTCRayHit16>(ctx, scene, er, rtcIntersect16, out);
      return;
    case EntryPoint::k1M: {
      std::vector<RTCRayHit> stream(er.size());
      for (std::size_t j = 0; j < er.size(); ++j) {
        auto* rh = reinterpret_cast<RTCRayHitN*>(&stream[j]);
        put_ray(RTCRayHitN_RayN(rh, 1), 1, 0, er[j], static_cast<unsigned>(j));
        put_no_hit(RTCRayHitN_HitN(rh, 1), 1, 0);
      }
      if (!stream.empty())
        rtcIntersect1M(scene, &ctx.rtc, stream.data(), static_cast<unsigned>(stream.size()), sizeof(RTCRayHit));
      for (std::size_t j = 0; j < er.size(); ++j)
        out[j] = JobOut{stream[j].ray.tfar, stream[j].hit.geomID, stream[j].hit.primID};
      return;
    }
  }
}

void run_occluded(QueryContext& ctx, RTCScene scene, EntryPoint entry, const std::vector<EmbreeRay>& er,
                  std::vector<JobOut>& out) {
  switch (entry) {
    case EntryPoint::k1:
      occluded_packets<1, RTCRay>(ctx, scene, er,
          [](const int*, RTCScene s, RTCIntersectContext* c, RTCRay* p) { rtcOccluded1(s, c, p); }, out);
      return;
    case EntryPoint::k4:
      occluded_packets<4, RTCRay4>(ctx, scene, er, rtcOccluded4, out);
      return;
    case EntryPoint::k8:
      occluded_packets<8, RTCRay8>(ctx, scene, er, rtcOccluded8, out);
      return;
    case EntryPoint::k16:
      occluded_packets<16, RTCRay16>(ctx, scene, er, rtcOccluded16, out);
      return;
    case EntryPoint::k1M: {
      std::vector<RTCRay> stream(er.size());
      for (std::size_t j = 0; j < er.size(); ++j)
        put_ray(reinterpret_cast<RTCRayN*>(&stream[j]), 1, 0, er[j], static_cast<unsigned>(j));
      if (!stream.empty())
        rtcOccluded1M(scene, &ctx.rtc, stream.data(), static_cast<unsigned>(stream.size()), sizeof(RTCRay));
      for (std::size_t j = 0; j < er.size(); ++j) out[j].tfar = stream[j].tfar;
      return;
    }
  }
}

[[noreturn]] void write_back_lost(std::size_t ray, const char* what) {
  throw std::logic_error("embree oracle: ray " + std::to_string(ray) + ": " + what);
}

}  // namespace

std::string_view entry_point_name(EntryPoint e) {
  switch (e) {
    case EntryPoint::k1: return "1";
    case EntryPoint::k4: return "4";
    case EntryPoint::k8: return "8";
    case EntryPoint::k16: return "16";
    case EntryPoint::k1M: return "1M";
  }
  return "?";
}

void trace(const EmbreeScene& scene, const RayBatch& rays, const TraceRequest& request, EntryPoint entry,
           TraceResult& out, TraceStats* stats) {
  const EmbreeScene::Impl& im = scene.impl();
  const std::size_t n = rays.size();
  const Fields f = request.fields;
  // As the library does (hit.h): t_exit only when the scene holds primitives whose hits are intervals.
  const bool intervals = !im.scene.boxes.empty() || !im.scene.obbs.empty() || !im.scene.grids.empty();
  out.hits.reset(rays.padded_size(), f, request.query, intervals);
  out.all.clear();

  std::vector<Ray> original(n);
  std::vector<std::uint8_t> valid(n, 0);
  std::vector<Job> jobs;
  std::vector<EmbreeRay> er;
  jobs.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    original[i] = rays.get(i);
    if (!is_valid(original[i])) continue;
    valid[i] = 1;
    const auto ray = static_cast<std::uint32_t>(i);
    if (original[i].tfar >= 0.0f) jobs.push_back(Job{ray, false});
    if (original[i].tnear < 0.0f) jobs.push_back(Job{ray, true});
  }
  for (const Job& j : jobs) er.push_back(embree_ray(original[j.ray], j.backward));

  TraceStats local_stats;
  std::string error;
  std::vector<Best> best(n);
  std::vector<std::uint8_t> occluded(n, 0);
  std::vector<HitRecord> records;
  QueryContext ctx;
  rtcInitIntersectContext(&ctx.rtc);
  ctx.impl = &im;
  ctx.rays = &original;
  ctx.jobs = &jobs;
  ctx.mode = request.query == Query::kClosest ? Mode::kClosest : request.query == Query::kAny ? Mode::kAny : Mode::kAll;
  ctx.best = &best;
  ctx.occluded = &occluded;
  ctx.records = &records;
  ctx.stats = stats ? stats : &local_stats;
  ctx.error = &error;
  ctx.stats->embree_rays += jobs.size();

  std::vector<JobOut> job_out(jobs.size());
  if (ctx.mode == Mode::kAny) run_occluded(ctx, im.rtc.get(), entry, er, job_out);
  else run_intersect(ctx, im.rtc.get(), entry, er, job_out);
  if (!error.empty()) throw std::runtime_error("embree oracle: " + error);
  im.rtc.check("rtcIntersect/rtcOccluded");

  // What Embree returned must agree with what the callbacks committed: a lane the callbacks wrote
  // but Embree did not carry back would be a silently lost hit.
  if (ctx.mode == Mode::kAny) {
    std::vector<std::uint8_t> embree_occluded(n, 0);
    for (std::size_t j = 0; j < jobs.size(); ++j)
      if (job_out[j].tfar == kNegInf) embree_occluded[jobs[j].ray] = 1;
    for (std::size_t i = 0; i < n; ++i)
      if (embree_occluded[i] != occluded[i]) write_back_lost(i, "rtcOccluded result disagrees with the callbacks");
  } else {
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      const Ray& r = original[jobs[j].ray];
      if (jobs[j].backward || r.tnear < 0.0f) continue;
      const Best& b = best[jobs[j].ray];
      const JobOut& o = job_out[j];
      const bool agrees = b.hit ? (o.geom == b.geom && o.prim == b.prim && o.tfar == widen_up(b.h.t))
                                : (o.geom == RTC_INVALID_GEOMETRY_ID && o.tfar == widen_up(r.tfar));
      if (!agrees) write_back_lost(jobs[j].ray, "rtcIntersect result disagrees with the callbacks");
    }
  }

  HitBuffer& hb = out.hits;
  for (std::size_t i = 0; i < hb.status.size(); ++i)
    if (i >= n || !valid[i]) hb.status[i] = kInvalid;

  if (ctx.mode == Mode::kClosest) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!valid[i] || !best[i].hit) continue;
      const Best& b = best[i];
      hb.status[i] = kHit;
      if (f & kFieldT) {
        hb.t[i] = b.h.t;
        if (!hb.t_exit.empty()) hb.t_exit[i] = b.h.t_exit;
      }
      if (f & kFieldId) {
        hb.id[i] = b.id;
        hb.sub[i] = b.sub;
      }
      if (f & kFieldNormal)
        for (int a = 0; a < 3; ++a) hb.ng[a][i] = b.h.ng[a];
      if (f & kFieldUV) {
        hb.u[i] = b.h.u;
        hb.v[i] = b.h.v;
      }
    }
    return;
  }
  if (ctx.mode == Mode::kAny) {
    for (std::size_t i = 0; i < n; ++i)
      if (valid[i] && occluded[i]) hb.status[i] = kHit;
    return;
  }

  // All and count. A primitive straddling t = 0 is reported by both halves of a split ray (and a
  // high-quality BVH may show a primitive twice): one primitive has one hit per ray.
  std::sort(records.begin(), records.end(), [](const HitRecord& a, const HitRecord& b) {
    return std::tie(a.ray, a.t, a.id, a.sub) < std::tie(b.ray, b.t, b.id, b.sub);
  });
  records.erase(std::unique(records.begin(), records.end(),
                            [](const HitRecord& a, const HitRecord& b) {
                              return a.ray == b.ray && a.id == b.id && a.sub == b.sub;
                            }),
                records.end());
  for (const HitRecord& r : records) {
    hb.status[r.ray] = kHit;
    if (request.query == Query::kCount) ++hb.count[r.ray];
  }
  if (request.query == Query::kCount) return;
  for (HitRecord& r : records) {
    if (!(f & kFieldT)) r.t = r.t_exit = 0.0f;
    if (!(f & kFieldId)) r.id = r.sub = -1;
    if (!(f & kFieldNormal)) r.ng = glm::vec3(0.0f);
    if (!(f & kFieldUV)) r.u = r.v = 0.0f;
  }
  out.all = std::move(records);
}

}  // namespace isect::embree
