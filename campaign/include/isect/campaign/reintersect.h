// isect/campaign/reintersect.h — self-hits after reintersection: rays that hit a closed mesh are
// continued from the hit point (reflected and transmitted), and a continued ray that hits the face
// it leaves is a self-hit. Per triangle variant × ISA × mesh, for two origins of the continued ray:
//   plain   the hit point p = v0 + u·e1 + v·e2 from the kernel's (u, v), rounded to float, tnear 0;
//   offset  offset_origin<Policy>() with the variant's recommended offset (isect/triangle/offset.h),
//           which tests/triangle_reintersect_test.cpp asserts has no self-hits.
// The incoming rays alternate between gen::leak_ray from inside the mesh and rays from outside
// aimed at the same targets; everything is traced through the registry (closest hit with u, v,
// then the all-hits query for the continued rays). Ray i depends only on (mesh, seed, i).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "isect/campaign/leaks.h"
#include "isect/dispatch.h"

namespace isect::campaign {

struct ReintersectOptions {
  std::vector<const Variant*> kernels;  ///< triangle.* (run_reintersect) or sphere.* (run_sphere_reintersect) variants; empty: all
  std::vector<Isa> isas;                ///< empty: every supported ISA
  std::uint64_t rays = 4096;            ///< incoming rays per mesh
  std::uint64_t seed = 1;
};

struct ReintersectCell {
  std::string kernel, isa, mesh;
  std::uint64_t incoming = 0;       ///< incoming rays
  std::uint64_t leaving = 0;        ///< continued rays (two per incoming hit)
  std::uint64_t self_plain = 0;     ///< continued rays from the rounded hit point that hit their own face
  std::uint64_t self_offset = 0;    ///< … from the recommended offset origin
  bool has_offset = true;           ///< false: the variant has no recommended offset (self_offset unused)
};

/// Runs every variant × ISA over the triangle meshes among `meshes` (quad meshes are skipped),
/// cells in parallel; the counts do not depend on the thread count. Cells come ordered by kernel,
/// ISA, mesh. Throws std::invalid_argument for a non-triangle variant or an unsupported ISA.
std::vector<ReintersectCell> run_reintersect(const std::vector<LeakMesh>& meshes, const ReintersectOptions& options);

/// The same count on spheres, per sphere variant × ISA × sphere case (`options.kernels`: sphere.*
/// variants; empty: all of them). The cases, named in ReintersectCell::mesh: "sphere r=1" (radius
/// in [1, 2), centre within 2 radii of the origin), "sphere r=2^-30", "sphere r=2^30" (the same
/// scaled) and "sphere far" (radius in [1, 2), centre 2^20 radii away). Incoming ray i of a case
/// starts 4 radii from the centre and aims at a point within 0.9 radii of it (so it hits);
/// traced through the registry (closest hit), it is continued from its hit point reflected and
/// transmitted, from the hit point rounded to float (plain) and from sphere_offset_origin<P>()
/// (offset, isect/quadric/sphere_offset.h). A continued ray is a self-hit when it leaves outwards
/// (the direction's cosine to the outward normal is > 0) and hits the sphere at all, or inwards and
/// its closest hit is nearer than half the chord, r·|cosine|. Continued rays closer than 2^-10 in
/// cosine to the tangent plane are not counted (as in tests/sphere_reintersect_test.cpp, where
/// sphere_offset.h's promise is asserted). Ray i depends only on (case, seed, i).
std::vector<ReintersectCell> run_sphere_reintersect(const ReintersectOptions& options);

/// The plain count on disks, planes, capped cylinders and cones, ellipsoids and general quadrics, per
/// variant × ISA × case (`options.kernels`: disk.*, plane.*, cylinder.*, cone.*, ellipsoid.*, quadric.*
/// variants, others are an error; empty:
/// all of them). These variants have no recommended origin offset, so only the plain origin is
/// counted (has_offset false). Cases, named "<shape> r=1", "<shape> r=2^-30", "<shape> r=2^30" and
/// "<shape> far" as for spheres, with size s in [2^e, 2^(e+1)) and a random orientation: a disk of
/// radius s, a plane through the centre, a capped cylinder of radius s/2 and length 2s, a capped
/// cone of that length with radii s/2 and s/8, an ellipsoid with semi-axes s, s/2, s/4, and that
/// ellipsoid as a general quadric (its ten coefficients rounded to float, clipped by a box 1.25 s
/// around the centre that holds it whole; no "far" case: 2^20 sizes from the origin the float
/// coefficients cannot hold it). Incoming rays as for spheres (4 s from the centre, aimed within 0.9 s
/// of it; some miss the disk, cylinder and ellipsoid); a hit is continued reflected about the
/// kernel's normal and transmitted, from the hit point rounded to float, tnear 0, skipping
/// directions within 2^-10 in cosine of the tangent plane. A continued ray is a self-hit when it
/// hits a disk or plane at all (a line meets them once), leaves one of the solids outwards and
/// hits it, or goes inwards and its closest hit is nearer than half the exact reference's last root
/// (where it leaves the solid). Ray i depends only on (type, case, seed, i).
std::vector<ReintersectCell> run_shape_reintersect(const ReintersectOptions& options);

/// {"format": "isect-reintersect-1", "seed", "rays_per_mesh", "cells": [{kernel, isa, mesh,
/// incoming, leaving, self_plain, self_offset (null without a recommended offset)}]}.
nlohmann::json reintersect_to_json(const std::vector<ReintersectCell>& cells, const ReintersectOptions& options);

}  // namespace isect::campaign
