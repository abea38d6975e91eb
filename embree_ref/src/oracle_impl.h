// Internals shared by the scene builder (scene.cpp) and the tracer (trace.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "isect/embree/oracle.h"

namespace isect::embree {

/// Number of PrimitiveType values the oracle knows (box, OBB, grid, triangle, quad, sphere, disk, plane,
/// cylinder, ellipsoid, cone, quadric).
inline constexpr int kTypeCount = 12;
static_assert(static_cast<int>(PrimitiveType::kTriangle) == 3 && static_cast<int>(PrimitiveType::kQuad) == 4 &&
                  static_cast<int>(PrimitiveType::kSphere) == 5 && static_cast<int>(PrimitiveType::kDisk) == 6 &&
                  static_cast<int>(PrimitiveType::kPlane) == 7 && static_cast<int>(PrimitiveType::kCylinder) == 8 &&
                  static_cast<int>(PrimitiveType::kEllipsoid) == 9 && static_cast<int>(PrimitiveType::kCone) == 10 &&
                  static_cast<int>(PrimitiveType::kQuadric) == 11,
              "the per-type arrays of the oracle are indexed by PrimitiveType");

/// isect::ref::plane as a callback (callbacks.cpp): planes of a table without a plane test use it.
PrimitiveFn reference_plane_callback();
/// isect::ref::cylinder as a callback (callbacks.cpp).
PrimitiveFn reference_cylinder_callback();
/// isect::ref::ellipsoid as a callback: ellipsoids of a table without an ellipsoid test use it.
PrimitiveFn reference_ellipsoid_callback();
/// isect::ref::cone as a callback: cones of a table without a cone test use it.
PrimitiveFn reference_cone_callback();
/// isect::ref::quadric as a callback: general quadrics of a table without a quadric test use it.
PrimitiveFn reference_quadric_callback();

struct GeomData {
  const EmbreeScene::Impl* impl = nullptr;
  PrimitiveType type = PrimitiveType::kBox;
  /// The native triangle geometry of quad halves (quads with one collinear half): primID indexes
  /// Impl::quad_halves.
  bool quad_halves = false;
};

/// What a callback needs about one Embree primitive.
struct PrimitiveRef {
  const void* ptr = nullptr;  ///< Box, Obb, Triangle, Quad or Sphere; for a cell, &cell
  Box cell;
  std::int32_t id = -1, sub = -1;
  bool skip = false;
};

/// A quad traced as one of its halves (the other one is collinear).
struct QuadHalf {
  std::uint32_t quad = 0;
  int half = 0;  ///< quad_half(q, half) is the triangle Embree holds
};

/// The closed box of a grid cell, cell = x + nx·(y + ny·z).
Box grid_cell_box(const Grid& g, std::int64_t cell);

struct EmbreeScene::Impl {
  Impl(const Device& device, const isect::Scene& scene, const CallbackTable& callbacks, BuildOptions options);

  PrimitiveRef primitive(PrimitiveType type, unsigned prim) const;
  bool type_of(unsigned geom, PrimitiveType& type) const;
  PrimitiveFn fn(PrimitiveType type) const {
    switch (type) {
      case PrimitiveType::kBox: return callbacks.box;
      case PrimitiveType::kObb: return callbacks.obb;
      case PrimitiveType::kGrid: return callbacks.cell;
      case PrimitiveType::kTriangle: return callbacks.triangle;
      case PrimitiveType::kQuad: return callbacks.quad;
      case PrimitiveType::kSphere: return nullptr;  // always Embree's native RTC_GEOMETRY_TYPE_SPHERE_POINT
      case PrimitiveType::kDisk: return nullptr;    // always RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT
      case PrimitiveType::kPlane: return callbacks.plane != nullptr ? callbacks.plane : reference_plane_callback();
      case PrimitiveType::kCylinder:
        return callbacks.cylinder != nullptr ? callbacks.cylinder : reference_cylinder_callback();
      case PrimitiveType::kEllipsoid:
        return callbacks.ellipsoid != nullptr ? callbacks.ellipsoid : reference_ellipsoid_callback();
      case PrimitiveType::kCone: return callbacks.cone != nullptr ? callbacks.cone : reference_cone_callback();
      case PrimitiveType::kQuadric:
        return callbacks.quadric != nullptr ? callbacks.quadric : reference_quadric_callback();
    }
    return nullptr;
  }
  /// Builds, commits and attaches one native geometry of `count` primitives with `corners` vertices
  /// each, with the native filters; fill(i, vertices) writes the 3·corners floats of primitive i.
  unsigned add_native(const Device& device, RTCGeometryType type, std::size_t count, unsigned corners,
                      GeomData* data, const std::function<void(std::size_t, float*)>& fill);
  bool native(PrimitiveType type) const {
    return type == PrimitiveType::kSphere || type == PrimitiveType::kDisk ||
           ((type == PrimitiveType::kTriangle || type == PrimitiveType::kQuad) && fn(type) == nullptr);
  }
  /// Builds and attaches the native sphere geometry (one point + radius per sphere, NaN for those
  /// left out) with the native filters.
  unsigned add_spheres(const Device& device);
  /// Builds and attaches the native oriented-disc geometry (point + radius and a normal per disk,
  /// NaN for those left out) with the native filters.
  unsigned add_disks(const Device& device);

  isect::Scene scene;
  CallbackTable callbacks;
  BuildOptions options;
  Scene rtc;
  std::vector<Geometry> geometries;
  std::array<unsigned, kTypeCount> geom_ids{};
  std::array<GeomData, kTypeCount> geom_data{};
  unsigned quad_half_geom = RTC_INVALID_GEOMETRY_ID;
  GeomData quad_half_data;
  std::vector<Unrepresentable> unrepresentable;
  std::vector<std::uint8_t> skip[kTypeCount];  ///< per type and index: left out of the Embree scene
  std::vector<RTCBounds> obb_bounds;           ///< exact bounds rounded outward
  std::vector<RTCBounds> plane_bounds;         ///< the cube |x| ≤ kPlaneExtent, flat for axis-aligned normals
  std::vector<RTCBounds> cylinder_bounds;      ///< min(p0, p1) − r … max(p0, p1) + r rounded outward, padded
  std::vector<RTCBounds> ellipsoid_bounds;     ///< a box around each ellipsoid, rounded outward
  std::vector<RTCBounds> cone_bounds;          ///< the cylinder bounds of the larger radius
  std::vector<std::int64_t> cell_offset;       ///< grids: first primID of each grid, then the total
  std::vector<QuadHalf> quad_halves;           ///< primIDs of the quad-half geometry
};

void intersect_fn(const RTCIntersectFunctionNArguments* args);
void occluded_fn(const RTCOccludedFunctionNArguments* args);
void record_filter_fn(const RTCFilterFunctionNArguments* args);
/// Intersection filter of the native triangle and quad geometries: applies the closed segment of
/// the original ray and the (t, id, sub) order, records all hits (rejecting them), keeps closest.
void native_filter_fn(const RTCFilterFunctionNArguments* args);
/// Occlusion filter of the native geometries: accepts only hits inside the original segment.
void native_occluded_filter_fn(const RTCFilterFunctionNArguments* args);

}  // namespace isect::embree
