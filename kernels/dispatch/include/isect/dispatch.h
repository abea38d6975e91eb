// isect/dispatch.h — run-time ISA selection and the registry of kernel variants.
//
// The kernels are header-only templates over the width K. This library instantiates each of them
// once per ISA, in a translation unit compiled with that ISA's flags, and lists them here under
// their stable dotted names (`box.slab`, `box.slab_robust`, …) with their contracts.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "isect/box_block.h"
#include "isect/hit.h"
#include "isect/ray.h"
#include "isect/scene.h"
#include "isect/quadric/shape_block.h"
#include "isect/quadric/sphere_block.h"
#include "isect/triangle_block.h"

namespace isect {

enum class Isa : int { kScalar = 0, kSse4 = 1, kAvx2 = 2, kAvx512 = 3 };
inline constexpr int kIsaCount = 4;
inline constexpr std::array<Isa, kIsaCount> kAllIsas = {Isa::kScalar, Isa::kSse4, Isa::kAvx2, Isa::kAvx512};

/// SIMD width of an ISA: 1, 4, 8, 16.
int width_of(Isa isa);
/// "scalar", "sse4", "avx2", "avx512".
std::string_view isa_name(Isa isa);
/// Parses an ISA name; nullopt for anything else ("auto" and "all" are the caller's business).
std::optional<Isa> parse_isa(std::string_view name);
/// True when this CPU (and OS) can run the ISA and the library was built with it.
bool isa_supported(Isa isa);
/// The widest supported ISA.
Isa best_isa();

/// What a variant promises; fuzz checks each item against the exact reference.
struct Contract {
  bool never_false_miss = false;  ///< every primitive the exact segment touches is reported
  bool never_false_hit = false;   ///< nothing is reported that the exact segment does not touch
  double max_ulp = -1.0;          ///< bound on |t − t_exact| in float ulps; < 0 means no bound
  bool isa_identical = true;      ///< identical bits at every width
  std::string_view text;          ///< one-line summary (the header comment has the full contract)
};

struct TraceRequest {
  Query query = Query::kClosest;
  Fields fields = kFieldT | kFieldId;
};

struct TraceResult {
  HitBuffer hits;               ///< closest, any, count
  std::vector<HitRecord> all;   ///< all: sorted by ray, then t, then id, then sub
};

/// Batches of at least this many rays (padded) get their closest, any and count results through
/// non-temporal stores, which bypass the caches: 2^21 rays are 64 MiB of ray data, more than a
/// last-level cache holds, so results written through the caches would be evicted before they are
/// read and cost a read of each output line besides its write. The values are the same either way;
/// the trace entry points end with a store fence, so the results are ordered before anything the
/// caller does next (another thread may read them). Smaller batches keep their results cached.
inline constexpr std::size_t kStreamingStoreRays = std::size_t(1) << 21;

/// Traces every ray of the batch against the primitives of one type in the scene.
using TraceFn = void (*)(const Scene&, const RayBatch&, const TraceRequest&, TraceResult&);

enum class PrimitiveType { kBox, kObb, kGrid, kTriangle, kQuad, kSphere, kDisk, kPlane, kCylinder, kEllipsoid, kCone, kQuadric };
std::string_view primitive_name(PrimitiveType t);

struct Variant {
  std::string_view name;     ///< stable dotted name
  std::string_view family;   ///< "box", "triangle", "quadric"
  PrimitiveType primitive;   ///< the primitive type it intersects
  bool is_default;           ///< the variant used for its primitive type when none is named
  Contract contract;
  std::array<TraceFn, kIsaCount> trace{};  ///< nullptr where the ISA was not built
};

/// Every registered variant, in a fixed order.
std::span<const Variant> variants();
/// A variant by exact name; nullptr when unknown.
const Variant* find_variant(std::string_view name);
/// The default variant for a primitive type.
const Variant& default_variant(PrimitiveType t);

/// Traces a scene that may hold several primitive types: for each type present, `chosen` names the
/// variant to use (or the default), and the per-type results are merged as the query defines
/// (closest: smallest t, ties smallest id; all: merged and sorted; count: summed; any: or-ed).
/// Throws std::invalid_argument if a chosen variant does not match its type or the ISA is missing.
void trace_scene(const Scene& scene, const RayBatch& rays, const TraceRequest& req, Isa isa,
                 std::span<const Variant* const> chosen, TraceResult& out);

/// One ray × M boxes (a BoxBlock), SIMD across boxes at the given ISA: writes t per padded slot and
/// hit bits (bit m of words[m / 32]). `robust` picks box.slab_robust, else box.slab.
using BlockFn = void (*)(const Ray&, const BoxBlockView&, float* t, std::uint32_t* hit_words);
BlockFn box_block_function(bool robust, Isa isa);

/// One ray × M triangles (a TriangleBlock), SIMD across triangles at the given ISA, with the kernel
/// of a triangle variant ("triangle.watertight", …): t per padded slot (0 where missed) and hit bits
/// (bit m of words[m / 32]), bit-identical to that variant's intersect_triangle(). Throws
/// std::invalid_argument for a name that is not a triangle variant or an unsupported ISA.
using TriangleBlockFn = void (*)(const Ray&, const TriangleBlockView&, float* t, std::uint32_t* hit_words);
TriangleBlockFn triangle_block_function(std::string_view variant, Isa isa);

/// One ray × M spheres (a SphereBlock), SIMD across spheres at the given ISA, with the kernel of a
/// sphere variant ("sphere.stable", …): per padded slot the sphere's nearer root in [tnear, tfar]
/// (0 where missed) and hit bits (bit m of words[m / 32]), bit-identical to that variant's
/// intersect_sphere(). Throws std::invalid_argument for a name that is not a sphere variant or an
/// unsupported ISA.
using SphereBlockFn = void (*)(const Ray&, const SphereBlockView&, float* t, std::uint32_t* hit_words);
SphereBlockFn sphere_block_function(std::string_view variant, Isa isa);

/// One ray × M disks, planes, cylinders, cones, ellipsoids or general quadrics (a ShapeBlock<P> of the variant's primitive
/// type), SIMD across primitives at the given ISA, with the kernel of a variant ("disk.stable",
/// "cylinder.fast", …): per padded slot the primitive's nearest hit in [tnear, tfar] (0 where
/// missed) and hit bits (bit m of words[m / 32]), bit-identical to the variant's scalar entry point.
/// `type` is the block's primitive type. Throws std::invalid_argument for a name that is not such a
/// variant of `type` or an unsupported ISA.
using ShapeBlockFn = void (*)(const Ray&, const ShapeBlockView&, float* t, std::uint32_t* hit_words);
ShapeBlockFn shape_block_function(std::string_view variant, PrimitiveType type, Isa isa);

}  // namespace isect
