// family_check.h — one ray against a few primitives of a family, through every registered variant of
// the family at every supported ISA and in every query mode, checked against the exact reference.
//
// Input layout (fuzz_box, fuzz_triangle, fuzz_quadric; make_seeds.cpp writes the same):
//   byte 0        flags: bit 0 = the ray uses the lattice encoding (fuzz_input.h); bits 1–4 = the
//                 field set of one extra closest query (checked against the all-fields one)
//   ray           read_ray(): 8 raw floats (32 bytes) or 8 lattice values (16 bytes)
//   records …     up to kMaxPrimitives, each a kind byte then the primitive's values; bit 7 of the
//                 kind byte = lattice encoding for this primitive, the rest picks the type:
//                   box family:      kind % 3 → Box (lo, hi) | Obb (center, half, axes columns) |
//                                    Grid (lo, hi, then 3 bytes: cells = 1 + b % kMaxGridCells)
//                   triangle family: kind % 2 → Triangle (v0, v1, v2) | Quad (v0 … v3)
//                   quadric family:  kind % 7 → Sphere (center, then radius: one value of the same
//                                    encoding) | Disk (center, normal, radius) | Plane (normal, offset) |
//                                    Cylinder (p0, p1, radius, then 1 byte: caps = b & 1)
//                                    | Ellipsoid (center, radii, axes[0], axes[1], axes[2])
//                                    | Cone (p0, r0, p1, r1, then 1 byte: caps = b & 1)
//                                    | Quadric (coef[0] … coef[9], lo, hi)
//                 There is always at least one record (a missing one reads as zeros).
//
// Invariants (a violation prints one line with every float in hex and aborts):
//  * no sanitizer report, no exception out of trace_scene;
//  * status kInvalid exactly when the exact reference says the ray is invalid, in every mode;
//  * every reported t is finite and tnear ≤ t ≤ t_exit ≤ tfar; ids and sub-indices exist;
//  * the modes agree: any, count > 0, a non-empty all list and a closest hit go together; count is
//    the length of the all list; the closest hit is the first all-hits record (t, id, sub); a
//    closest query with fewer fields reports the same values in the fields it has;
//  * results are bit-identical to the scalar width at every ISA when every variant in use promises
//    contract.isa_identical;
//  * each variant's contract against the exact reference: never_false_miss, never_false_hit,
//    max_ulp (only where the exact t is 0 or |t| ≥ 2^-100, as in campaign/src/fuzz.cpp);
//  * sub-indices: grid cells of the grid, 0 or 1 (the root) for spheres, ellipsoids and general quadrics, 0 for disks and planes,
//    0 … 3 (the piece) for cylinders, −1 otherwise;
//  * Embree (embree/oracle.h) on the same scene: invalid rays kInvalid; records with ids in the
//    scene and t in [tnear, tfar]; for scenes of user geometry only (the box family, planes, cylinders, ellipsoids, cones, general quadrics), the entry point
//    the input picks (4, 8, 16, 1M) gives the bits of rtcIntersect1; with the exact reference as the
//    callback, the boxes, OBBs, planes, cylinders, ellipsoids, cones and quadrics Embree reports are exactly those the exact segment touches,
//    each at the reference's t (rays Embree cannot represent are not compared; a primitive Embree
//    misses counts only where embree::node_tests_keep holds, the padding covering its node tests'
//    rounding and the drift of a direction component below embree::kEmbreeMinDirection; plane hits
//    beyond embree::kPlaneExtent / 2 are not compared).
// Mixed scenes (a Box and an Obb, a Triangle and a Quad) run each variant together with the
// variant of the same algorithm for the other types (box.slab_robust with obb.slab_robust,
// triangle.watertight with quad.watertight; the type's default where there is none), so the
// merging in trace_scene is checked too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "fuzz_input.h"
#include "isect/hit.h"
#include "isect/scene.h"

namespace isect::fuzz {

inline constexpr int kMaxPrimitives = 4;
inline constexpr int kMaxGridCells = 8;

using AnyPrimitive = std::variant<Box, Obb, Grid, Triangle, Quad, Sphere, Disk, Plane, Cylinder, Ellipsoid, Cone, Quadric>;
inline constexpr int kTypeCount = 12;  ///< alternatives of AnyPrimitive, in PrimitiveType order

/// A decoded input: one ray and its primitives, in id order.
struct FamilyCase {
  Ray ray;
  std::vector<AnyPrimitive> prims;
  Fields extra_fields = 0;
};

enum class Family { kBox, kTriangle, kQuadric };

/// Decodes an input in the layout above.
FamilyCase decode_case(Family family, const std::uint8_t* data, std::size_t size);
/// The raw encoding of a case (decode_case reads it back bit-exactly).
std::string encode_case(Family family, const FamilyCase& c);

/// Runs and checks the case; on a violation prints `target: …` on one line and aborts.
void check_case(Family family, const FamilyCase& c, const char* target);

/// One line with every float in hex: the ray and each primitive.
std::string describe_case(const FamilyCase& c);

}  // namespace isect::fuzz
