// The two callback tables the oracle ships: the exact reference and the scalar kernels.
// Grid cells arrive as the closed isect::Box between grid_boundary planes (primitives.h).
#include "isect/box.h"
#include "isect/embree/oracle.h"
#include "isect/obb.h"
#include "isect/quadric/cone.h"
#include "isect/quadric/cylinder.h"
#include "isect/quadric/ellipsoid.h"
#include "isect/quadric/general.h"
#include "isect/quadric/planar.h"
#include "isect/reference.h"

namespace isect::embree {
namespace {

bool from_exact(const ref::ExactHit& e, UserHit& hit) {
  if (e.status != kHit) return false;
  hit.t = e.t;
  hit.t_exit = e.t_exit;
  hit.ng = e.ng;
  hit.u = e.u;
  hit.v = e.v;
  return true;
}

bool ref_box(const Ray& ray, const void* p, UserHit& hit) {
  return from_exact(ref::box(ray, *static_cast<const Box*>(p)), hit);
}
bool ref_obb(const Ray& ray, const void* p, UserHit& hit) {
  return from_exact(ref::obb(ray, *static_cast<const Obb*>(p)), hit);
}

bool from_single(const SingleHit& s, UserHit& hit) {
  if (!s.hit) return false;
  hit.t = s.t;
  hit.t_exit = s.t_exit;
  hit.ng = s.ng;
  hit.u = s.u;
  hit.v = s.v;
  return true;
}

bool ref_plane(const Ray& ray, const void* p, UserHit& hit) {
  const ref::ExactPlanarHit e = ref::plane(ray, *static_cast<const Plane*>(p));
  if (e.status != kHit) return false;
  hit.t = hit.t_exit = e.t;
  hit.ng = e.ng;
  hit.u = hit.v = 0.0f;  // the reference has no (u, v) for planes
  return true;
}

template <class Policy>
bool kernel_plane(const Ray& ray, const void* p, UserHit& hit) {
  const PlanarHit h = intersect_plane<Policy>(ray, *static_cast<const Plane*>(p));
  if (!h.hit) return false;
  hit.t = hit.t_exit = h.t;
  hit.ng = h.ng;
  hit.u = h.u;
  hit.v = h.v;
  return true;
}

/// Cylinders and cones: the closest piece of the exact reference (Exact: ref::cylinder, ref::cone).
template <class P, ref::ExactCylinderHit (*Exact)(const Ray&, const P&)>
bool ref_axial(const Ray& ray, const void* p, UserHit& hit) {
  const ref::ExactCylinderHit e = Exact(ray, *static_cast<const P*>(p));
  if (e.status != kHit) return false;
  hit.t = hit.t_exit = e.t;
  hit.ng = e.ng;
  hit.u = hit.v = 0.0f;  // the reference has no (u, v) for cylinders and cones
  hit.sub = e.sub;
  return true;
}
constexpr PrimitiveFn ref_cylinder = ref_axial<Cylinder, ref::cylinder>;
constexpr PrimitiveFn ref_cone = ref_axial<Cone, ref::cone>;

bool ref_ellipsoid(const Ray& ray, const void* p, UserHit& hit) {
  const ref::ExactSphereHit e = ref::ellipsoid(ray, *static_cast<const Ellipsoid*>(p));
  if (e.status != kHit) return false;
  hit.t = hit.t_exit = e.t;
  hit.ng = e.ng;
  hit.u = hit.v = 0.0f;  // the reference has no (u, v) for ellipsoids
  hit.sub = e.sub;
  return true;
}

/// Cylinders and cones: the closest piece of a scalar kernel (Fn: intersect_cylinder<…>, intersect_cone<…>).
template <class P, CylinderHit (*Fn)(const Ray&, const P&)>
bool kernel_axial(const Ray& ray, const void* p, UserHit& hit) {
  const CylinderHit h = Fn(ray, *static_cast<const P*>(p));
  if (!h.hit) return false;
  hit.t = hit.t_exit = h.t;
  hit.ng = h.ng;
  hit.u = h.u;
  hit.v = h.v;
  hit.sub = h.sub;
  return true;
}

bool ref_quadric(const Ray& ray, const void* p, UserHit& hit) {
  const ref::ExactQuadricHit e = ref::quadric(ray, *static_cast<const Quadric*>(p));
  if (e.status != kHit) return false;
  hit.t = hit.t_exit = e.t;
  hit.ng = e.ng;
  hit.u = hit.v = 0.0f;  // the reference has no (u, v) for general quadrics
  hit.sub = e.sub;
  return true;
}

/// A two-root shape's scalar kernel (SphereHitPair) as a callback: the nearer hit root, its sub.
template <class P, SphereHitPair (*Intersect)(const Ray&, const P&)>
bool kernel_pair(const Ray& ray, const void* p, UserHit& hit) {
  const SphereHitPair h = Intersect(ray, *static_cast<const P*>(p));
  if (!h.hit[0] && !h.hit[1]) return false;
  const int k = h.hit[0] ? 0 : 1;
  hit.t = hit.t_exit = h.t[k];
  hit.ng = h.ng[k];
  hit.u = h.u[k];
  hit.v = h.v[k];
  hit.sub = k;
  return true;
}

template <class Policy>
bool kernel_box(const Ray& ray, const void* p, UserHit& hit) {
  return from_single(intersect_single<Policy>(ray, *static_cast<const Box*>(p)), hit);
}
template <class Policy>
bool kernel_obb(const Ray& ray, const void* p, UserHit& hit) {
  return from_single(intersect_single<Policy>(ray, *static_cast<const Obb*>(p)), hit);
}

}  // namespace

PrimitiveFn reference_plane_callback() { return ref_plane; }
PrimitiveFn reference_cylinder_callback() { return ref_cylinder; }
PrimitiveFn reference_ellipsoid_callback() { return ref_ellipsoid; }
PrimitiveFn reference_cone_callback() { return ref_cone; }

PrimitiveFn reference_quadric_callback() { return ref_quadric; }

const CallbackTable& reference_callbacks() {
  static const CallbackTable table{"reference", ref_box, ref_obb, ref_box, nullptr, nullptr, ref_plane, ref_cylinder,
                                   ref_ellipsoid, ref_cone, ref_quadric};
  return table;
}

const CallbackTable& kernel_callbacks() {
  static const CallbackTable table{"box.slab",           kernel_box<BoxFast>, kernel_obb<BoxFast>, kernel_box<BoxFast>,
                                   nullptr,              nullptr,             kernel_plane<PlaneFast>,
                                   kernel_axial<Cylinder, intersect_cylinder<CylinderFast>>,
                                   kernel_pair<Ellipsoid, intersect_ellipsoid<EllipsoidFast>>,
                                   kernel_axial<Cone, intersect_cone<ConeFast>>,
                                   kernel_pair<Quadric, intersect_quadric<QuadricFast>>};
  return table;
}

const CallbackTable& robust_kernel_callbacks() {
  static const CallbackTable table{"box.slab_robust", kernel_box<BoxRobust>, kernel_obb<BoxRobust>,
                                   kernel_box<BoxRobust>, nullptr, nullptr, kernel_plane<PlaneStable>,
                                   kernel_axial<Cylinder, intersect_cylinder<CylinderStable>>,
                                   kernel_pair<Ellipsoid, intersect_ellipsoid<EllipsoidStable>>,
                                   kernel_axial<Cone, intersect_cone<ConeStable>>,
                                   kernel_pair<Quadric, intersect_quadric<QuadricStable>>};
  return table;
}

}  // namespace isect::embree
