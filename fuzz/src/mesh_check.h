// mesh_check.h — what a mesh the loaders return must satisfy (mesh_io.h): finite vertices, face
// indices in range, counts within int32.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include "isect/primitives.h"
#include "parser_check.h"

namespace isect::fuzz {

inline void check_mesh(const Mesh& m, const char* target) {
  if (m.vertices.size() > INT32_MAX || m.faces.size() > INT32_MAX) parser_violation(target, "more than 2^31-1 vertices or faces");
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (!all_finite(m.vertices[i])) parser_violation(target, "vertex " + std::to_string(i) + " is not finite");
  for (std::size_t f = 0; f < m.faces.size(); ++f)
    for (std::int32_t ix : m.faces[f])
      if (ix < 0 || static_cast<std::size_t>(ix) >= m.vertices.size())
        parser_violation(target, "face " + std::to_string(f) + " has index " + std::to_string(ix) + " out of range");
}

}  // namespace isect::fuzz
