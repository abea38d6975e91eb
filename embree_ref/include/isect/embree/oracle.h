// isect/embree/oracle.h — the Embree oracle: an isect::Scene as an Embree 3 scene, traced through
// Embree's own entry points and reported as an isect::TraceResult.
//
// Embree decides which primitives a ray reaches (its BVH). Boxes, OBBs and grid cells are user
// geometry whose ray–primitive test is a pluggable CallbackTable: reference_callbacks() (the exact
// reference, isect/reference.h) or kernel_callbacks() (the scalar kernels, isect/box.h). Triangles
// and quads are Embree's own RTC_GEOMETRY_TYPE_TRIANGLE / RTC_GEOMETRY_TYPE_QUAD, so Embree computes
// t, u, v and Ng itself, unless the table names a triangle / quad test (then they are user geometry
// like the boxes). Conventions (docs/embree.md):
//   * one geometry per primitive type; primID = index in that type's array (grids: one primitive
//     per cell, primID = cells of the earlier grids + x + nx·(y + ny·z)); ids map back to the
//     isect::Scene global id, the cell or mesh face to HitRecord::sub;
//   * the callbacks always see the original isect::Ray (found through the Embree ray id) and accept
//     t in the closed interval [tnear, current tfar]; equal t is broken by (id, sub) like the library;
//     native triangle and quad hits pass through filter functions that apply the same rules;
//   * Embree's segments start at 0: a ray with tnear < 0 is traced as two exact Embree rays, the
//     forward part [max(tnear, 0), tfar] and the reversed part (−dir) [max(−tfar, 0), −tnear];
//   * bounds given to Embree are padded outward (kBoundsPadding), so Embree's culling does not
//     decide a boundary case (for which rays: node_tests_keep): the callbacks decide on the exact
//     primitive;
//   * native hits are Embree's t, u, v, Ng (the library's conventions, other rounding: compare
//     normals with a tolerance); with the default flags Embree's Möller test excludes t = tnear,
//     which the widened segment repairs except at t = 0 (an origin on the surface is not a hit);
//   * a quad with one collinear half is traced as its other half (a native triangle);
//   * spheres are Embree's native RTC_GEOMETRY_TYPE_SPHERE_POINT (one point + radius each); Embree
//     shows both roots to the filters, which apply the segment and report the root as sub (0
//     entering, 1 exiting, from the sign of Ng·dir) and Ng normalized (Embree gives p − c);
//   * disks are Embree's native RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT (point + radius, normal
//     buffer); the filters apply the segment, report sub 0 and Ng = n/|n| (docs/embree.md lists
//     where Embree's point-disc semantics differ from the library's disk);
//   * planes are user geometry (CallbackTable::plane, the exact reference when it is nullptr)
//     bounded by the cube |x| ≤ kPlaneExtent (flat on the normal's axis when the normal is
//     axis-aligned): hits beyond it are not seen;
//   * cylinders are user geometry (CallbackTable::cylinder, the exact reference when it is nullptr)
//     bounded by min(p0, p1) − r … max(p0, p1) + r; the callback reports the closest piece in the
//     segment (UserHit::sub), so Embree's all-hits list has one record per cylinder and ray;
//   * cones likewise (CallbackTable::cone), bounded as the cylinder of the larger radius;
//   * primitives Embree would drop at commit (non-finite or |x| > 1.844e18 bounds or vertices,
//     unbounded OBBs, grids with too many cells) are left out and listed in
//     EmbreeScene::unrepresentable(); degenerate ones (is_degenerate) are left out silently;
//   * RTC_SCENE_FLAG_ROBUST by default (BuildOptions::robust);
//   * MXCSR is left as the caller set it (ScopedFtzDaz in isect/embree/ftz.h).
//
//   isect::embree::Device device("threads=1");
//   isect::embree::EmbreeScene es(device, scene, isect::embree::reference_callbacks());
//   isect::TraceResult out;
//   isect::embree::trace(es, rays, {isect::Query::kClosest, isect::kAllFields},
//                        isect::embree::EntryPoint::k16, out);
#pragma once

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "isect/dispatch.h"
#include "isect/embree/ftz.h"
#include "isect/embree/handles.h"
#include "isect/hit.h"
#include "isect/ray.h"
#include "isect/scene.h"

namespace isect::embree {

/// What a ray–primitive callback reports: t and t_exit in the ray's own parameter, the outward
/// normal of the entered face and the (u, v) of the entry point (the family's conventions). For
/// triangles and quads t_exit = t, ng = (v1 − v0) × (v2 − v0) of the (half) triangle hit and (u, v)
/// as primitives.h defines them.
struct UserHit {
  float t = 0.0f, t_exit = 0.0f;
  glm::vec3 ng{0.0f};
  float u = 0.0f, v = 0.0f;
  /// The piece or part hit, for primitives with several (cylinders: the piece 0 … 3; ellipsoids:
  /// the root, 0 entering, 1 exiting; general quadrics: the root, 0 the smaller, 1 the larger); −1
  /// keeps the primitive's own sub-index.
  std::int32_t sub = -1;
};

/// One ray against one primitive; true on a hit inside [ray.tnear, ray.tfar]. `primitive` points to
/// an isect::Box (boxes and grid cells), an isect::Obb, an isect::Triangle, an isect::Quad or an
/// isect::Plane or an isect::Ellipsoid (spheres and disks have no callback: they are always native).
using PrimitiveFn = bool (*)(const Ray& ray, const void* primitive, UserHit& hit);

/// The per-primitive-type tests the Embree callbacks run.
struct CallbackTable {
  std::string_view name;  ///< "reference", "box.slab", …
  PrimitiveFn box = nullptr;
  PrimitiveFn obb = nullptr;
  PrimitiveFn cell = nullptr;  ///< a grid cell, passed as the closed isect::Box of grid_boundary planes
  /// Triangles (and mesh faces): nullptr traces them as Embree's native triangle geometry, so Embree
  /// computes the hit; a function makes them user geometry whose hits it computes ("our kernel inside
  /// Embree's BVH").
  PrimitiveFn triangle = nullptr;
  /// Quads: nullptr for Embree's native quad geometry, else user geometry like `triangle`.
  PrimitiveFn quad = nullptr;
  /// Planes (always user geometry): nullptr uses the exact reference (isect::ref::plane).
  PrimitiveFn plane = nullptr;
  /// Cylinders (always user geometry): nullptr uses the exact reference (isect::ref::cylinder).
  PrimitiveFn cylinder = nullptr;
  /// Ellipsoids (always user geometry, bounded by their box): nullptr uses the exact reference
  /// (isect::ref::ellipsoid). A callback reports one root per call, the nearest in the segment.
  PrimitiveFn ellipsoid = nullptr;
  /// Cones (always user geometry, like cylinders): nullptr uses the exact reference (isect::ref::cone).
  PrimitiveFn cone = nullptr;
  /// General quadrics (always user geometry, bounded by their clip box): nullptr uses the exact
  /// reference (isect::ref::quadric). A callback reports one root per call, the nearest in the segment.
  PrimitiveFn quadric = nullptr;
};

/// isect::ref::box / isect::ref::obb / isect::ref::plane / isect::ref::cylinder / isect::ref::ellipsoid /
/// isect::ref::cone / isect::ref::quadric (exact; cells through ref::box on the cell
/// box); native triangles and quads.
const CallbackTable& reference_callbacks();
/// isect::intersect_single<isect::BoxFast> for boxes, OBBs and cells (`box.slab`, `obb.slab`),
/// isect::intersect_plane<isect::PlaneFast> for planes, isect::intersect_cylinder<isect::CylinderFast>,
/// isect::intersect_ellipsoid<isect::EllipsoidFast> for ellipsoids, isect::intersect_cone<isect::ConeFast>,
/// isect::intersect_quadric<isect::QuadricFast> for general quadrics; native triangles and quads.
const CallbackTable& kernel_callbacks();
/// isect::intersect_single<isect::BoxRobust> (`box.slab_robust`, `obb.slab_robust`),
/// isect::intersect_plane<isect::PlaneStable>, isect::intersect_cylinder<isect::CylinderStable>,
/// isect::intersect_ellipsoid<isect::EllipsoidStable>, isect::intersect_cone<isect::ConeStable>,
/// isect::intersect_quadric<isect::QuadricStable>;
/// native triangles and quads.
const CallbackTable& robust_kernel_callbacks();

/// Largest coordinate magnitude Embree keeps at commit (rtcCommitScene(3): "values greater than
/// 1.844E18f" are dropped). Bounds (user geometry) or vertices (native triangles and quads) reaching
/// it are reported unrepresentable.
inline constexpr float kEmbreeMaxCoordinate = 1.844e18f;
/// Smallest direction component magnitude Embree's BVH traversal handles as given: it raises the
/// magnitude of smaller components, ±0 included, to this value before taking reciprocals
/// (docs/embree.md). Its node tests then follow a line that drifts from the ray by up to
/// t·2·kEmbreeMinDirection on that axis, so beyond t ≈ padding / (2·kEmbreeMinDirection) it can
/// cull a node holding a primitive the ray touches on a face plane or edge (node_tests_keep).
inline constexpr float kEmbreeMinDirection = 1e-18f;
/// Outward padding of the bounds given to Embree, on every axis kBoundsPadding·m + kBoundsPaddingAbs
/// with m the largest coordinate magnitude of the primitive's exact bounds (docs/embree.md: Embree's
/// traversal skips nodes whose planes the ray lies in or ends on, and its node test for user
/// geometry rounds; padding keeps primitives away from node planes by more than that).
inline constexpr float kBoundsPadding = 0x1p-12f;
inline constexpr float kBoundsPaddingAbs = 0x1p-40f;
/// Bound on the error of Embree's fast BVH node test (the one it uses for user geometry, also with
/// RTC_SCENE_FLAG_ROBUST), in units of the coordinates it works with: on axis a the slab test of a
/// node plane at coordinate p is off by at most kNodeTestError·(|p| + |org_a|) along that axis
/// (a reciprocal good to about 2^-22, the products and the difference rounded to float: about
/// 2^-21.5 in all; this is twice that, rounded up to a power of two; measured to hold down to 2^-24,
/// EmbreeOracle.NodeTestsKeepWhatTheirPredicateSays).
inline constexpr double kNodeTestError = 0x1p-20;
/// Half the side of the cube that bounds a plane's user primitive (2^60 ≈ 1.15e18, inside Embree's range).
inline constexpr float kPlaneExtent = 0x1p60f;
/// Most grid cells the oracle turns into user primitives (one BVH leaf each).
inline constexpr std::int64_t kMaxGridCells = std::int64_t{1} << 24;

/// The bounds the oracle gives Embree for primitive `index` of `type` in `scene`, for the types it
/// builds as user geometry (box, OBB, plane, cylinder, ellipsoid, cone, general quadric), padded
/// outward as above. False when it would leave the primitive out for its bounds (a singular OBB, a
/// plane whose flat coordinate is beyond kPlaneExtent, bounds beyond kEmbreeMaxCoordinate) and for
/// the other types. Degenerate primitives are not checked here: pass the ones the scene keeps.
bool user_bounds(const isect::Scene& scene, PrimitiveType type, std::size_t index, RTCBounds& out);

/// True when Embree's node tests cannot cull the user primitive `index` of `type` (as user_bounds)
/// for ray r with a hit at parameter t (the exact t of the original ray; either half of a split
/// ray): on every axis the padding exceeds the node test's rounding, kNodeTestError·(|bound| +
/// |org|), plus, for a direction component Embree raises to kEmbreeMinDirection, the drift
/// |t|·2·kEmbreeMinDirection of its line. Then the oracle with the exact reference as the callback
/// finds the primitive whenever the exact segment touches it; for other rays Embree may miss it.
/// False also for what user_bounds rejects and for non-finite rays or t.
bool node_tests_keep(const isect::Scene& scene, PrimitiveType type, std::size_t index, const Ray& r, float t);

struct BuildOptions {
  /// RTC_SCENE_FLAG_ROBUST (for native triangles and quads, conservative BVH node tests and
  /// Embree's robust Plücker test; the oracle's default) or RTC_SCENE_FLAG_NONE (Embree's fast
  /// traversal and Möller–Trumbore test, which may skip primitives the ray grazes). User geometry
  /// is traversed with the fast node test either way (node_tests_keep).
  bool robust = true;
  RTCBuildQuality quality = RTC_BUILD_QUALITY_MEDIUM;
};

/// A primitive the oracle cannot hand to Embree; comparisons count these apart.
struct Unrepresentable {
  PrimitiveType type = PrimitiveType::kBox;
  std::int32_t index = -1;  ///< index in the scene's array of that type
  std::int32_t id = -1;     ///< global id in the isect::Scene
  std::string reason;       ///< one line, e.g. "bounds exceed Embree's 1.844e18 range"
};

/// How the oracle calls Embree.
enum class EntryPoint {
  k1,   ///< rtcIntersect1 / rtcOccluded1, one ray at a time
  k4,   ///< rtcIntersect4 / rtcOccluded4 packets (valid mask for the tail)
  k8,   ///< rtcIntersect8 / rtcOccluded8
  k16,  ///< rtcIntersect16 / rtcOccluded16
  k1M,  ///< rtcIntersect1M / rtcOccluded1M, one stream of every ray
};
inline constexpr std::array<EntryPoint, 5> kAllEntryPoints = {EntryPoint::k1, EntryPoint::k4, EntryPoint::k8,
                                                              EntryPoint::k16, EntryPoint::k1M};
/// "1", "4", "8", "16", "1M".
std::string_view entry_point_name(EntryPoint e);

/// Counters of one trace, to show which packet widths Embree really handed to the callbacks.
struct TraceStats {
  std::array<std::uint64_t, 17> calls_by_width{};  ///< callback invocations by N (1 … 16)
  std::uint64_t active_lanes = 0;                  ///< valid lanes over all invocations
  std::uint64_t filter_calls = 0;                  ///< rtcFilterIntersection calls (all, count)
  std::uint64_t embree_rays = 0;                   ///< Embree rays traced (rays with tnear < 0 ≤ tfar count twice)
  std::uint64_t native_candidates = 0;             ///< hits of native triangles / quads shown to the filters
};

/// An isect::Scene built as an Embree scene. Keeps a copy of the primitives (the callbacks read it).
class EmbreeScene {
 public:
  /// Builds and commits the Embree scene. Throws EmbreeError on Embree failures.
  EmbreeScene(const Device& device, const isect::Scene& scene, const CallbackTable& callbacks,
              BuildOptions options = {});
  ~EmbreeScene();
  EmbreeScene(EmbreeScene&&) noexcept;
  EmbreeScene& operator=(EmbreeScene&&) noexcept;

  /// Primitives left out of the Embree scene, in order of global id.
  const std::vector<Unrepresentable>& unrepresentable() const;
  /// Embree geometry id of a primitive type; RTC_INVALID_GEOMETRY_ID when the scene has none.
  /// Quads with one collinear half live in a second geometry (quad_half_geom_id()).
  unsigned geom_id(PrimitiveType type) const;
  /// The native triangle geometry holding the valid half of each quad whose other half is collinear
  /// (docs/embree.md); RTC_INVALID_GEOMETRY_ID when there is none or quads are user geometry.
  unsigned quad_half_geom_id() const;
  /// True when the primitive type is Embree's native geometry (triangles and quads without a
  /// callback, spheres and disks always), false for user geometry.
  bool is_native(PrimitiveType type) const;
  const isect::Scene& scene() const;
  const CallbackTable& callbacks() const;
  const BuildOptions& options() const;
  RTCScene handle() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Traces every ray of the batch with the chosen Embree entry point and fills `out` exactly as the
/// library does (dispatch.h): closest (t, t_exit, id, sub, normal, uv as requested), any
/// (rtcOccluded*), all (every hit recorded by an intersection filter that rejects it, sorted by
/// ray, t, id, sub), count. Rays invalid per isect::is_valid are not traced: status kInvalid.
void trace(const EmbreeScene& scene, const RayBatch& rays, const TraceRequest& request, EntryPoint entry,
           TraceResult& out, TraceStats* stats = nullptr);

}  // namespace isect::embree
