// Internal interface between dispatch.cpp and the per-ISA units of the quadric family
// (quadric_isa.cpp), on top of jobs.h: plain function pointers only.
#pragma once

#include "jobs.h"

namespace isect::detail {

/// The sphere variants, in the order of QuadricKernelTable::sphere.
enum SphereVariant : int { kSphereNaive, kSphereStable, kSphereDouble, kSphereVariantCount };

/// The disk and plane variants, in the order of QuadricKernelTable::disk and ::plane.
enum PlanarVariant : int { kPlanarFast, kPlanarStable, kPlanarVariantCount };

/// The cylinder variants, in the order of QuadricKernelTable::cylinder.
enum CylinderVariant : int { kCylinderFast, kCylinderStable, kCylinderVariantCount };

/// The ellipsoid variants, in the order of QuadricKernelTable::ellipsoid.
enum EllipsoidVariant : int { kEllipsoidFast, kEllipsoidStable, kEllipsoidVariantCount };

/// The cone variants, in the order of QuadricKernelTable::cone.
enum ConeVariant : int { kConeFast, kConeStable, kConeVariantCount };

/// The general-quadric variants, in the order of QuadricKernelTable::quadric.
enum QuadricVariant : int { kQuadricFast, kQuadricStable, kQuadricVariantCount };

/// sphere.*, disk.*, plane.*, cylinder.*, ellipsoid.*, cone.* and quadric.* variants, one table per ISA index (defined in quadric_isa.cpp).
struct QuadricKernelTable {
  void (*sphere[kSphereVariantCount])(const Job<Sphere>&);
  void (*disk[kPlanarVariantCount])(const Job<Disk>&);
  void (*plane[kPlanarVariantCount])(const Job<Plane>&);
  void (*cylinder[kCylinderVariantCount])(const Job<Cylinder>&);
  void (*ellipsoid[kEllipsoidVariantCount])(const Job<Ellipsoid>&);
  void (*cone[kConeVariantCount])(const Job<Cone>&);
  void (*quadric[kQuadricVariantCount])(const Job<Quadric>&);
};
template <int IsaIndex>
const QuadricKernelTable& quadric_kernel_table();
template <>
const QuadricKernelTable& quadric_kernel_table<0>();
template <>
const QuadricKernelTable& quadric_kernel_table<1>();
template <>
const QuadricKernelTable& quadric_kernel_table<2>();
template <>
const QuadricKernelTable& quadric_kernel_table<3>();

}  // namespace isect::detail
