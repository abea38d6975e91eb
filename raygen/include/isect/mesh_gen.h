// isect/mesh_gen.h — generated closed meshes with shared vertices, and leak rays from inside them.
//
// A watertight kernel never lets a ray from inside a closed mesh escape between two faces: every
// leak ray must hit some face. The meshes are built from shared vertices (a face's neighbours read
// the same floats), wound so that ng = (v1 − v0) × (v2 − v0) points outward, and computed without
// libm (the sphere's sines and cosines come from a polynomial evaluated in double), so every build
// produces the same vertices.
//
//   const isect::Mesh m = isect::gen::uv_sphere({0, 0, 0}, 1.0f, 32, 16);
//   for (std::uint64_t i = 0; i < n; ++i) {
//     const isect::gen::LeakRay l = isect::gen::leak_ray(m, {0, 0, 0}, seed, i);
//     // l.ray must hit the mesh; l.target / l.face say where it was aimed.
//   }
#pragma once

#include <glm/vec3.hpp>

#include <cstdint>

#include "isect/primitives.h"
#include "isect/ray.h"

namespace isect::gen {

/// Sphere of n_lon meridians and n_lat − 1 rings of latitude (polar angles π·j/n_lat, j = 1 … n_lat−1)
/// around the z axis, plus one vertex at each pole (centre ± radius·z): n_lon·(n_lat − 1) + 2
/// vertices, no duplicated seam vertices, 2·n_lon·(n_lat − 1) triangles wound outward. Vertex
/// coordinates are centre + radius·(sin θ cos φ, sin θ sin φ, cos θ) in double, rounded once.
/// Throws std::invalid_argument for n_lon < 3, n_lat < 2, more than 2^26 vertices, a non-finite
/// centre or a radius that is not finite and > 0.
Mesh uv_sphere(glm::vec3 center, float radius, int n_lon, int n_lat);

/// Surface of the cube centre ± half, each face an n×n grid of squares split along the diagonal
/// from its (low, low) to its (high, high) corner: 6n² + 2 vertices, shared along the cube's
/// edges and corners, 12n² triangles wound outward. Grid coordinates are centre + half·(2i − n)/n
/// in double, rounded once (exact for power-of-two n with dyadic centre and half). Throws
/// std::invalid_argument for n < 1, n > 1024, or a centre or half that is not finite (half > 0).
Mesh tessellated_cube(glm::vec3 center, float half, int n);

/// The same faces with vertices scale·p + offset, computed in double and rounded to float once.
Mesh transformed(const Mesh& m, glm::vec3 offset, float scale);

/// True when every face has three distinct in-range indices, every undirected edge is used by
/// exactly two faces in opposite directions (closed, consistently oriented), and the faces around
/// each vertex form a single fan (no two sheets pinched at a vertex). Unused vertices are allowed.
/// False for a mesh without faces.
bool is_closed_manifold(const Mesh& m);

enum class LeakTarget { kFace, kEdge, kVertex };

struct LeakRay {
  Ray ray;
  LeakTarget target;
  std::int32_t face;   ///< the face whose interior point, edge or corner was aimed at
  glm::vec3 point;     ///< the aimed-at point (ray.dir = point − ray.org, rounded to float)
};

/// Ray number `index` from the interior point `inside` aimed at: a random interior point of a random
/// face (kFace; barycentrics ≥ 1/64 each, rounded to float), the lerp of the two vertices of a
/// random edge of a random face (kEdge; every edge of a closed mesh is shared; the exact lerp at a
/// uniform fraction, rounded to float once), or exactly a vertex of a random face (kVertex), by
/// index % 3. tnear = 0, tfar = kMaxFloat, dir = point − inside computed in double and rounded to
/// float once. A pure function of (mesh, inside, seed, index). Throws std::invalid_argument for a
/// mesh without faces or a face index out of range.
LeakRay leak_ray(const Mesh& m, glm::vec3 inside, std::uint64_t seed, std::uint64_t index);

}  // namespace isect::gen
