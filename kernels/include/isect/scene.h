// isect/scene.h — a scene holds only the primitive types it uses.
//
// Every primitive has a global id: its index in the order the scene was given (scene files list
// primitives in one array). Each per-type array keeps the ids of its members beside it.
#pragma once

#include <cstdint>
#include <vector>

#include "isect/primitives.h"

namespace isect {

template <class P>
struct PrimitiveArray {
  std::vector<P> items;
  std::vector<std::int32_t> ids;
  std::vector<std::int32_t> subs;  ///< sub-index of each item (face of a mesh), −1 for a standalone primitive
  bool empty() const { return items.empty(); }
  std::size_t size() const { return items.size(); }
  void push(const P& p, std::int32_t id, std::int32_t sub = -1) {
    items.push_back(p);
    ids.push_back(id);
    subs.push_back(sub);
  }
};

struct Scene {
  PrimitiveArray<Box> boxes;
  PrimitiveArray<Obb> obbs;
  PrimitiveArray<Grid> grids;
  PrimitiveArray<Triangle> triangles;  ///< standalone triangles and the faces of meshes
  PrimitiveArray<Quad> quads;
  PrimitiveArray<Sphere> spheres;
  PrimitiveArray<Disk> disks;
  PrimitiveArray<Plane> planes;
  PrimitiveArray<Cylinder> cylinders;
  PrimitiveArray<Ellipsoid> ellipsoids;
  PrimitiveArray<Cone> cones;
  PrimitiveArray<Quadric> quadrics;
  std::int32_t next_id = 0;

  std::int32_t add(const Box& b) { boxes.push(b, next_id); return next_id++; }
  std::int32_t add(const Obb& b) { obbs.push(b, next_id); return next_id++; }
  std::int32_t add(const Grid& g) { grids.push(g, next_id); return next_id++; }
  std::int32_t add(const Triangle& t) { triangles.push(t, next_id); return next_id++; }
  std::int32_t add(const Quad& q) { quads.push(q, next_id); return next_id++; }
  std::int32_t add(const Sphere& s) { spheres.push(s, next_id); return next_id++; }
  std::int32_t add(const Disk& d) { disks.push(d, next_id); return next_id++; }
  std::int32_t add(const Plane& p) { planes.push(p, next_id); return next_id++; }
  std::int32_t add(const Cylinder& c) { cylinders.push(c, next_id); return next_id++; }
  std::int32_t add(const Ellipsoid& e) { ellipsoids.push(e, next_id); return next_id++; }
  std::int32_t add(const Cone& c) { cones.push(c, next_id); return next_id++; }
  std::int32_t add(const Quadric& q) { quadrics.push(q, next_id); return next_id++; }
  /// A mesh is one primitive: face f becomes a Triangle with the mesh's id and sub-index f.
  /// Face indices must be in range (loaders check them); out-of-range faces throw std::out_of_range.
  std::int32_t add(const Mesh& m) {
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
      const auto& ix = m.faces[f];
      triangles.push(Triangle{m.vertices.at(static_cast<std::size_t>(ix[0])), m.vertices.at(static_cast<std::size_t>(ix[1])),
                              m.vertices.at(static_cast<std::size_t>(ix[2]))},
                     next_id, static_cast<std::int32_t>(f));
    }
    return next_id++;
  }
  std::size_t primitive_count() const { return static_cast<std::size_t>(next_id); }
};

}  // namespace isect
