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
  bool empty() const { return items.empty(); }
  std::size_t size() const { return items.size(); }
  void push(const P& p, std::int32_t id) {
    items.push_back(p);
    ids.push_back(id);
  }
};

struct Scene {
  PrimitiveArray<Box> boxes;
  PrimitiveArray<Obb> obbs;
  PrimitiveArray<Grid> grids;
  std::int32_t next_id = 0;

  std::int32_t add(const Box& b) { boxes.push(b, next_id); return next_id++; }
  std::int32_t add(const Obb& b) { obbs.push(b, next_id); return next_id++; }
  std::int32_t add(const Grid& g) { grids.push(g, next_id); return next_id++; }
  std::size_t primitive_count() const { return static_cast<std::size_t>(next_id); }
};

}  // namespace isect
