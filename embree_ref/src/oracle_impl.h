// Internals shared by the scene builder (scene.cpp) and the tracer (trace.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "isect/embree/oracle.h"

namespace isect::embree {

struct GeomData {
  const EmbreeScene::Impl* impl = nullptr;
  PrimitiveType type = PrimitiveType::kBox;
};

/// What a callback needs about one Embree primitive.
struct PrimitiveRef {
  const void* ptr = nullptr;  ///< Box or Obb; for a cell, &cell
  Box cell;
  std::int32_t id = -1, sub = -1;
  bool skip = false;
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
    }
    return nullptr;
  }

  isect::Scene scene;
  CallbackTable callbacks;
  BuildOptions options;
  Scene rtc;
  std::vector<Geometry> geometries;
  std::array<unsigned, 3> geom_ids{};
  std::array<GeomData, 3> geom_data{};
  std::vector<Unrepresentable> unrepresentable;
  std::vector<std::uint8_t> skip[3];     ///< per type and index: left out of the Embree scene
  std::vector<RTCBounds> obb_bounds;     ///< exact bounds rounded outward
  std::vector<std::int64_t> cell_offset; ///< grids: first primID of each grid, then the total
};

void intersect_fn(const RTCIntersectFunctionNArguments* args);
void occluded_fn(const RTCOccludedFunctionNArguments* args);
void record_filter_fn(const RTCFilterFunctionNArguments* args);

}  // namespace isect::embree
