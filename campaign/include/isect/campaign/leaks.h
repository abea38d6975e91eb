// isect/campaign/leaks.h — watertightness campaigns: rays from inside closed meshes.
//
// A ray whose origin lies strictly inside a closed mesh and whose segment runs to kMaxFloat must
// cross the surface (Jordan–Brouwer), so with closed triangles a miss is a leak, whatever the
// mesh's shape. Rays come from gen::leak_ray (raygen's mesh_gen.h): aimed at interior points of
// faces, at float lerps of the two vertices of shared edges, and exactly at vertices, in turn.
// Each ray is traced with the any-hit query against the whole mesh (brute force), per variant and
// ISA. Ray i depends only on (mesh, seed, i): any thread count gives the same counts.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "isect/dispatch.h"
#include "isect/primitives.h"

namespace isect::campaign {

/// A closed mesh to shoot from: as triangles (for triangle.*) or as quads (for quad.*), never both.
struct LeakMesh {
  std::string name;
  Mesh triangles;              ///< the triangles (for quad meshes: the quads' halves, used to aim rays)
  std::vector<Quad> quads;     ///< non-empty for a quad mesh
  glm::vec3 inside{0.0f};      ///< a point strictly inside
};

/// Generated closed meshes with shared vertices: a UV sphere and a tessellated cube as triangles, and
/// a cube of quads, each at the origin and offset by 1e5 along every axis.
std::vector<LeakMesh> generated_leak_meshes();
/// The triangle meshes of a CGAL demo mesh folder (scripts/fetch-meshes.sh) that are closed manifolds,
/// with an inside point found by exact ray parity; `skipped` receives "name: reason" for the others.
/// `names` (file stems, e.g. "bunny00") restricts the set; empty: every .off file.
std::vector<LeakMesh> real_leak_meshes(const std::string& dir, std::vector<std::string>& skipped,
                                       const std::vector<std::string>& names = {});

struct LeakOptions {
  std::vector<const Variant*> kernels;  ///< empty: every triangle and quad variant
  std::vector<Isa> isas;                ///< empty: every supported ISA
  std::uint64_t rays = 30000;           ///< rays per mesh
  std::uint64_t seed = 1;
  int threads = 0;                      ///< 0: all cores
  std::function<void(std::uint64_t, std::uint64_t)> progress;  ///< (rays done, total); may be empty
};

/// One (variant, ISA, mesh) cell; leaks are split by what the ray was aimed at.
struct LeakCell {
  std::string kernel, isa, mesh;
  std::uint64_t seed = 0;
  std::uint64_t rays[3] = {0, 0, 0};   ///< by target: face, edge, vertex
  std::uint64_t leaks[3] = {0, 0, 0};
  std::vector<std::pair<std::uint64_t, std::string>> first_failures;  ///< up to 5, smallest ray index first
  std::uint64_t total_rays() const { return rays[0] + rays[1] + rays[2]; }
  std::uint64_t total_leaks() const { return leaks[0] + leaks[1] + leaks[2]; }
};

struct LeakReport {
  std::uint64_t seed = 0, rays = 0;
  std::vector<LeakCell> cells;  ///< ordered by kernel, isa, mesh
};

/// Runs every chosen variant × ISA over the meshes it applies to (triangle.* on triangle meshes,
/// quad.* on quad meshes). Throws std::invalid_argument for unsupported ISAs or non-mesh variants.
LeakReport run_leaks(const std::vector<LeakMesh>& meshes, const LeakOptions& options);

nlohmann::json to_json(const LeakReport& r);
/// A plain-text table: leaks per million rays by variant × ISA × mesh.
std::string summary_table(const LeakReport& r);

}  // namespace isect::campaign
