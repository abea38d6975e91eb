// EmbreeColumn (see embree_column.h): the oracle's scenes, or perf's direct path (native geometry,
// or one user primitive).
//
// Timing set-up, chosen to give Embree its best case rather than the oracle's strictest one:
// a single-threaded device ("threads=1", like our kernels), RTC_SCENE_FLAG_NONE (Embree's own
// default traversal and, for native triangles, its Möller–Trumbore test, not the oracle's robust
// flag), FTZ/DAZ on during the trace as Embree's manual recommends. User geometry (the box family's
// unit box and the shapes Embree lacks) runs the library's scalar fast kernel as its callback.
#include "isect/perf/embree_column.h"

#include <embree3/rtcore.h>

#include <exception>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "isect/embree/ftz.h"
#include "isect/embree/handles.h"
#include "isect/embree/oracle.h"
#include "isect/perf/workload.h"

namespace isect::perf {

namespace {
constexpr float kInfinity = std::numeric_limits<float>::infinity();
}

std::string_view embree_path_name(EmbreePath p) { return p == EmbreePath::kOracle ? "oracle" : "direct"; }

struct EmbreeColumn::Impl {
  virtual ~Impl() = default;
  virtual void run(const RayBatch& rays, Query q, Fields f) const = 0;
  virtual void closest(const RayBatch& rays, EmbreeHits& out) const = 0;
  virtual void occluded(const RayBatch& rays, std::vector<std::int32_t>& status) const = 0;
};

namespace {

embree::BuildOptions fast_options() {
  embree::BuildOptions o;
  o.robust = false;
  return o;
}

// The oracle's scene: user geometry for the box family, native triangles and quads behind its filters.
struct OracleImpl final : EmbreeColumn::Impl {
  embree::Device device{"threads=1"};
  embree::EmbreeScene scene;
  bool box_column;
  mutable TraceResult out;

  OracleImpl(const Scene& s, bool box) : scene(device, s, embree::kernel_callbacks(), fast_options()), box_column(box) {}

  void run(const RayBatch& rays, Query q, Fields f) const override {
    const embree::ScopedFtzDaz ftz;
    TraceRequest req{Query::kClosest, kFieldT};
    if (!box_column) req = TraceRequest{q, q == Query::kAny || q == Query::kCount ? Fields{0} : f};
    embree::trace(scene, rays, req, embree::EntryPoint::k16, out);
  }
  void closest(const RayBatch& rays, EmbreeHits& h) const override {
    {
      const embree::ScopedFtzDaz ftz;
      embree::trace(scene, rays, TraceRequest{Query::kClosest, kFieldT | kFieldId}, embree::EntryPoint::k16, out);
    }
    const std::size_t n = rays.padded_size();
    h.status.assign(n, 0);
    h.t.assign(n, kInfinity);
    h.id.assign(n, -1);
    for (std::size_t i = 0; i < n && i < out.hits.status.size(); ++i) {
      if (out.hits.status[i] != kHit) continue;
      h.status[i] = 1;
      h.t[i] = out.hits.t[i];
      h.id[i] = out.hits.id[i];
    }
  }
  void occluded(const RayBatch& rays, std::vector<std::int32_t>& status) const override {
    {
      const embree::ScopedFtzDaz ftz;
      embree::trace(scene, rays, TraceRequest{Query::kAny, 0}, embree::EntryPoint::k16, out);
    }
    status.assign(rays.padded_size(), 0);
    for (std::size_t i = 0; i < status.size() && i < out.hits.status.size(); ++i) status[i] = out.hits.status[i] == kHit;
  }
};

// A primitive Embree has no geometry for, as perf's lean user geometry: one primitive, the
// oracle's padded bounds, and the library's scalar kernel (embree::kernel_callbacks(), the same
// test the oracle's kernel scenes run) called lane by lane from callbacks that take packets of any
// width N. No filter, no per-ray bookkeeping: what a renderer that adds such a shape to Embree pays.
struct UserPrimitive {
  Scene scene;  // owns the primitive `prim` points into
  const void* prim = nullptr;
  embree::PrimitiveFn test = nullptr;
  RTCBounds bounds{};
};

void user_bounds_fn(const RTCBoundsFunctionArguments* a) {
  *a->bounds_o = static_cast<const UserPrimitive*>(a->geometryUserPtr)->bounds;
}

Ray user_ray(RTCRayN* rays, unsigned n, unsigned l) {
  Ray r;
  r.org = glm::vec3(RTCRayN_org_x(rays, n, l), RTCRayN_org_y(rays, n, l), RTCRayN_org_z(rays, n, l));
  r.dir = glm::vec3(RTCRayN_dir_x(rays, n, l), RTCRayN_dir_y(rays, n, l), RTCRayN_dir_z(rays, n, l));
  r.tnear = RTCRayN_tnear(rays, n, l);
  r.tfar = RTCRayN_tfar(rays, n, l);
  return r;
}

void user_intersect_fn(const RTCIntersectFunctionNArguments* a) {
  const auto& up = *static_cast<const UserPrimitive*>(a->geometryUserPtr);
  RTCRayN* rays = RTCRayHitN_RayN(a->rayhit, a->N);
  RTCHitN* hits = RTCRayHitN_HitN(a->rayhit, a->N);
  for (unsigned l = 0; l < a->N; ++l) {
    if (a->valid[l] == 0) continue;
    embree::UserHit h;
    if (!up.test(user_ray(rays, a->N, l), up.prim, h)) continue;
    RTCRayN_tfar(rays, a->N, l) = h.t;
    RTCHitN_Ng_x(hits, a->N, l) = h.ng.x;
    RTCHitN_Ng_y(hits, a->N, l) = h.ng.y;
    RTCHitN_Ng_z(hits, a->N, l) = h.ng.z;
    RTCHitN_u(hits, a->N, l) = h.u;
    RTCHitN_v(hits, a->N, l) = h.v;
    RTCHitN_primID(hits, a->N, l) = a->primID;
    RTCHitN_geomID(hits, a->N, l) = a->geomID;
    RTCHitN_instID(hits, a->N, l, 0) = a->context->instID[0];
  }
}

void user_occluded_fn(const RTCOccludedFunctionNArguments* a) {
  const auto& up = *static_cast<const UserPrimitive*>(a->geometryUserPtr);
  for (unsigned l = 0; l < a->N; ++l) {
    if (a->valid[l] == 0) continue;
    embree::UserHit h;
    if (up.test(user_ray(a->ray, a->N, l), up.prim, h)) RTCRayN_tfar(a->ray, a->N, l) = -kInfinity;
  }
}

/// The library's scalar kernel for a user-geometry type (the fast variant, as the oracle's kernel
/// scenes use), and the one primitive of `s` it reads.
std::pair<embree::PrimitiveFn, const void*> user_test(const Scene& s, PrimitiveType type) {
  const embree::CallbackTable& k = embree::kernel_callbacks();
  switch (type) {
    case PrimitiveType::kBox: return {k.box, &s.boxes.items.at(0)};
    case PrimitiveType::kObb: return {k.obb, &s.obbs.items.at(0)};
    case PrimitiveType::kPlane: return {k.plane, &s.planes.items.at(0)};
    case PrimitiveType::kCylinder: return {k.cylinder, &s.cylinders.items.at(0)};
    case PrimitiveType::kEllipsoid: return {k.ellipsoid, &s.ellipsoids.items.at(0)};
    case PrimitiveType::kCone: return {k.cone, &s.cones.items.at(0)};
    case PrimitiveType::kQuadric: return {k.quadric, &s.quadrics.items.at(0)};
    default: throw std::invalid_argument("no user-geometry column for " + std::string(primitive_name(type)) + "s");
  }
}

// perf's own integration: native geometry or one user primitive, no filters, SoA rays copied into Embree's packets.
struct DirectImpl final : EmbreeColumn::Impl {
  embree::Device device{"threads=1"};
  embree::Scene scene{device, RTC_SCENE_FLAG_NONE, RTC_BUILD_QUALITY_MEDIUM};
  // Outputs, owned here so that a timed call allocates nothing.
  mutable std::vector<std::int32_t> status, id;
  mutable std::vector<float> t, u, v, ng[3];
  std::unique_ptr<UserPrimitive> user;  // user geometry only: what its callbacks read

  // corners: 3 (triangles) or 4 (quads) vertices per primitive, primitive after primitive.
  DirectImpl(const std::vector<glm::vec3>& corners, unsigned per_prim) {
    const std::size_t prims = corners.size() / per_prim;
    embree::Geometry geom(device, per_prim == 3 ? RTC_GEOMETRY_TYPE_TRIANGLE : RTC_GEOMETRY_TYPE_QUAD);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), corners.size()));
    geom.check("rtcSetNewGeometryBuffer(vertex)");
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_INDEX, 0,
                                                              per_prim == 3 ? RTC_FORMAT_UINT3 : RTC_FORMAT_UINT4,
                                                              per_prim * sizeof(unsigned), prims));
    geom.check("rtcSetNewGeometryBuffer(index)");
    for (std::size_t k = 0; k < corners.size(); ++k)
      for (int a = 0; a < 3; ++a) vb[3 * k + a] = corners[k][a];
    for (std::size_t k = 0; k < corners.size(); ++k) ib[k] = static_cast<unsigned>(k);
    geom.commit();
    geom.attach(scene);
    scene.commit();
  }

  // One native sphere (RTC_GEOMETRY_TYPE_SPHERE_POINT, a vertex x, y, z, radius).
  explicit DirectImpl(const Sphere& sp) {
    embree::Geometry geom(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
    geom.check("rtcSetNewGeometryBuffer(vertex)");
    for (int a = 0; a < 3; ++a) vb[a] = sp.center[a];
    vb[3] = sp.radius;
    geom.commit();
    geom.attach(scene);
    scene.commit();
  }

  // One native disc (RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT: a vertex x, y, z, radius and a normal).
  explicit DirectImpl(const Disk& dk) {
    embree::Geometry geom(device, RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT);
    auto* vb = static_cast<float*>(
        rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
    geom.check("rtcSetNewGeometryBuffer(vertex)");
    auto* nb = static_cast<float*>(
        rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_NORMAL, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 1));
    geom.check("rtcSetNewGeometryBuffer(normal)");
    for (int a = 0; a < 3; ++a) {
      vb[a] = dk.center[a];
      nb[a] = dk.normal[a];
    }
    vb[3] = dk.radius;
    geom.commit();
    geom.attach(scene);
    scene.commit();
  }

  // One user-geometry primitive: the one primitive of unit_scene(type), tested by the scalar kernel.
  explicit DirectImpl(PrimitiveType type) : user(std::make_unique<UserPrimitive>()) {
    user->scene = unit_scene(type);
    std::tie(user->test, user->prim) = user_test(user->scene, type);
    if (user->test == nullptr) throw std::invalid_argument("no scalar kernel callback for this type");
    if (!embree::user_bounds(user->scene, type, 0, user->bounds))
      throw std::invalid_argument("the oracle has no bounds for this primitive");
    embree::Geometry geom(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geom.get(), 1);
    rtcSetGeometryUserData(geom.get(), user.get());
    rtcSetGeometryBoundsFunction(geom.get(), user_bounds_fn, nullptr);
    rtcSetGeometryIntersectFunction(geom.get(), user_intersect_fn);
    rtcSetGeometryOccludedFunction(geom.get(), user_occluded_fn);
    geom.check("rtcSetGeometry*(user)");
    geom.commit();
    geom.attach(scene);
    scene.commit();
  }

  void size(std::size_t n, Fields f) const {
    status.resize(n);
    t.resize(n);
    id.resize(n);
    const std::size_t m = (f & (kFieldNormal | kFieldUV)) ? n : 0;
    u.resize(m);
    v.resize(m);
    for (auto& a : ng) a.resize(m);
  }

  static void load(const RayBatch& rays, std::size_t i, RTCRay16& r, int* valid) {
    for (int l = 0; l < 16; ++l) {
      r.org_x[l] = rays.org(0)[i + l];
      r.org_y[l] = rays.org(1)[i + l];
      r.org_z[l] = rays.org(2)[i + l];
      r.dir_x[l] = rays.dir(0)[i + l];
      r.dir_y[l] = rays.dir(1)[i + l];
      r.dir_z[l] = rays.dir(2)[i + l];
      r.tnear[l] = rays.tnear()[i + l];
      r.tfar[l] = rays.tfar()[i + l];
      r.time[l] = 0.0f;
      r.mask[l] = ~0u;
      r.id[l] = static_cast<unsigned>(l);
      r.flags[l] = 0;
      valid[l] = r.tnear[l] <= r.tfar[l] ? -1 : 0;  // padding lanes (tnear > tfar) are not traced
    }
  }

  template <bool kAllFields>
  void intersect(const RayBatch& rays) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    const std::size_t n = rays.padded_size();
    for (std::size_t i = 0; i < n; i += 16) {
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      load(rays, i, rh.ray, valid);
      for (int l = 0; l < 16; ++l) rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect16(valid, scene.get(), &ctx, &rh);
      for (int l = 0; l < 16; ++l) {
        const bool hit = rh.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID;
        status[i + l] = hit ? 1 : 0;
        t[i + l] = hit ? rh.ray.tfar[l] : kInfinity;
        id[i + l] = hit ? static_cast<std::int32_t>(rh.hit.primID[l]) : -1;
        if constexpr (kAllFields) {
          u[i + l] = hit ? rh.hit.u[l] : 0.0f;
          v[i + l] = hit ? rh.hit.v[l] : 0.0f;
          ng[0][i + l] = hit ? rh.hit.Ng_x[l] : 0.0f;
          ng[1][i + l] = hit ? rh.hit.Ng_y[l] : 0.0f;
          ng[2][i + l] = hit ? rh.hit.Ng_z[l] : 0.0f;
        }
      }
    }
  }

  void occluded(const RayBatch& rays) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    const std::size_t n = rays.padded_size();
    for (std::size_t i = 0; i < n; i += 16) {
      alignas(64) RTCRay16 r;
      alignas(64) int valid[16];
      load(rays, i, r, valid);
      rtcOccluded16(valid, scene.get(), &ctx, &r);
      for (int l = 0; l < 16; ++l) status[i + l] = r.tfar[l] == -kInfinity ? 1 : 0;
    }
  }

  void run(const RayBatch& rays, Query q, Fields f) const override {
    // RayBatch pads to kMaxWidth = 16 lanes, so every packet is whole.
    static_assert(kMaxWidth % 16 == 0);
    const embree::ScopedFtzDaz ftz;
    size(rays.padded_size(), q == Query::kClosest ? f : Fields{0});
    if (q == Query::kAny) occluded(rays);
    else if (q == Query::kClosest && (f & (kFieldNormal | kFieldUV))) intersect<true>(rays);
    else intersect<false>(rays);
  }
  void closest(const RayBatch& rays, EmbreeHits& h) const override {
    run(rays, Query::kClosest, kFieldT | kFieldId);
    h.status = status;
    h.t = t;
    h.id = id;
  }
  void occluded(const RayBatch& rays, std::vector<std::int32_t>& out) const override {
    run(rays, Query::kAny, 0);
    out = status;
  }
};

std::vector<glm::vec3> corners_of(const std::vector<Triangle>& tris) {
  std::vector<glm::vec3> c;
  for (const Triangle& t : tris) c.insert(c.end(), {t.v0, t.v1, t.v2});
  return c;
}

}  // namespace

EmbreeColumn EmbreeColumn::create() { return create(PrimitiveType::kBox, EmbreePath::kOracle); }

EmbreeColumn EmbreeColumn::create(PrimitiveType type, EmbreePath path) {
  EmbreeColumn c;
  const bool box = workload_family(type) == PrimitiveType::kBox;
  // Embree has native triangles, quads, spheres and discs; anything else only the oracle's user
  // geometry can hold.
  c.path_ = path;
  try {
    if (box && path == EmbreePath::kOracle) c.impl_ = std::make_shared<OracleImpl>(unit_scene(PrimitiveType::kBox), true);
    else if (box) c.impl_ = std::make_shared<DirectImpl>(PrimitiveType::kBox);
    else if (path == EmbreePath::kOracle) c.impl_ = std::make_shared<OracleImpl>(unit_scene(type), false);
    else if (type == PrimitiveType::kTriangle) c.impl_ = std::make_shared<DirectImpl>(corners_of({kUnitTriangle}), 3);
    else if (type == PrimitiveType::kSphere) c.impl_ = std::make_shared<DirectImpl>(kUnitSphere);
    else if (type == PrimitiveType::kDisk) c.impl_ = std::make_shared<DirectImpl>(kUnitDisk);
    else if (type == PrimitiveType::kQuad)
      c.impl_ = std::make_shared<DirectImpl>(
          std::vector<glm::vec3>{kUnitQuad.v0, kUnitQuad.v1, kUnitQuad.v2, kUnitQuad.v3}, 4);
    else c.impl_ = std::make_shared<DirectImpl>(type);  // user geometry
    c.status_ = "measured";
  } catch (const std::exception& e) {
    c.impl_.reset();
    c.status_ = std::string("not measured: Embree scene failed: ") + e.what();
  }
  return c;
}

EmbreeColumn EmbreeColumn::create(const std::vector<Triangle>& triangles, EmbreePath path) {
  EmbreeColumn c;
  c.path_ = path;
  try {
    if (path == EmbreePath::kDirect) {
      c.impl_ = std::make_shared<DirectImpl>(corners_of(triangles), 3);
    } else {
      Scene s;
      for (const Triangle& t : triangles) s.add(t);
      c.impl_ = std::make_shared<OracleImpl>(s, false);
    }
    c.status_ = "measured";
  } catch (const std::exception& e) {
    c.impl_.reset();
    c.status_ = std::string("not measured: Embree scene failed: ") + e.what();
  }
  return c;
}

EmbreeColumn EmbreeColumn::disabled(std::string why) {
  EmbreeColumn c;
  c.status_ = std::move(why);
  return c;
}

void EmbreeColumn::trace(const RayBatch& rays, EmbreeHits& out) const {
  if (!impl_) throw std::logic_error("EmbreeColumn::trace: column unavailable (" + status_ + ")");
  impl_->closest(rays, out);
}

void EmbreeColumn::trace(const RayBatch& rays, float* t, std::int32_t* status) const {
  EmbreeHits h;
  trace(rays, h);
  for (std::size_t i = 0; i < rays.padded_size(); ++i) {
    status[i] = h.status[i];
    t[i] = h.t[i];
  }
}

void EmbreeColumn::occluded(const RayBatch& rays, std::vector<std::int32_t>& status) const {
  if (!impl_) throw std::logic_error("EmbreeColumn::occluded: column unavailable (" + status_ + ")");
  impl_->occluded(rays, status);
}

void EmbreeColumn::run(const RayBatch& rays, Query query, Fields fields) const {
  if (!impl_) throw std::logic_error("EmbreeColumn::run: column unavailable (" + status_ + ")");
  impl_->run(rays, query, fields);
}

Measurement EmbreeColumn::measure(const RayBatch& rays, double min_time, int repetitions, Query query,
                                  Fields fields) const {
  if (!impl_) throw std::logic_error("EmbreeColumn::measure: column unavailable (" + status_ + ")");
  const Impl& im = *impl_;
  return perf::measure([&] { im.run(rays, query, fields); }, min_time, repetitions);
}

}  // namespace isect::perf
