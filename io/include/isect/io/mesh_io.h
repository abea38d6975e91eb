// isect/io/mesh_io.h — triangle meshes from OFF, OBJ and PLY files.
//
//   const isect::Mesh bunny = isect::io::load_mesh("bunny.off");   // by extension
//   scene.add(bunny);
//
// Every loader returns an isect::Mesh (primitives.h): the vertices as floats and triangle faces.
// What all formats share:
//  * Polygons with n > 3 vertices are fan-triangulated around their first vertex:
//    (i0, i1, i2), (i0, i2, i3), …, (i0, i(n−2), i(n−1)), in that order, so face f of the file
//    becomes n − 2 consecutive triangles. This is exact for convex planar polygons; a concave or
//    non-planar polygon gets the fan's surface, not a best triangulation.
//  * Faces with repeated or collinear vertices are kept as the file gives them (every ray misses
//    such a triangle, primitives.h), so triangle counts match the file.
//  * Coordinates are rounded to float once, from their text (float_text.h: decimal or hex, a
//    nonzero value that rounds to zero or past the float range is an error) or from the binary
//    value (PLY double and integer types round once to nearest).
//  * Every malformed input throws InputError (error.h) with one line naming the place:
//    `FILE:LINE: message` for text, `FILE: byte OFFSET (ELEMENT INDEX): message` for binary PLY.
//    Bad numbers, missing or extra values, truncated files, indices out of range, faces with fewer
//    than 3 vertices, non-finite coordinates (naming the vertex), unsupported header features.
//  * Counts in a header are checked against the size of the file before anything is reserved, so a
//    corrupt count gives an error, not a huge allocation.
//  * At most 2^31 − 1 vertices and triangles (Mesh indices and scene sub-indices are int32).
//
// OFF (Geomview): a header keyword `OFF`, optionally with the prefixes `ST`, `C`, `N` (in the order
// `[ST][C][N]OFF`), then `nv nf [ne]` (on the keyword's line or the next), nv vertex lines and nf
// face lines `k i0 … i(k−1) [colour]` with 0-based indices. Each vertex and each face is one line.
// A vertex line is x y z, then a normal (3 values) with N, a colour (3 or 4 values) with C and a
// texture coordinate (2 values) with ST; a face line may end with a colour of 1, 3 or 4 values.
// Normals, colours and texture coordinates must be numbers and are not kept. `#` starts a comment
// anywhere on a line; blank lines are skipped; nothing but comments may follow the last face.
// Not supported (errors): `4OFF` (homogeneous), `nOFF` (other dimensions), `OFF BINARY`.
//
// OBJ (Wavefront): `v x y z`, optionally `v x y z w` with w = 1 (other weights are an error) or
// `v x y z r g b` (a colour, not kept); `f` with at least three vertex references
// `i`, `i/j`, `i//k` or `i/j/k`: 1-based, or negative for relative to the end (−1 is the latest `v`).
// Texture and normal indices j, k are checked against the `vt` and `vn` seen so far and not kept.
// Skipped without reading their values: `vt`, `vn`, `vp`, `g`, `o`, `s`, `usemtl`, `mtllib`,
// comments (`#`) and blank lines. Any other statement (`l`, `p`, curves, surfaces, …) is an error,
// so nothing a file gives is dropped unseen. A line ending in `\` continues on the next line.
//
// PLY (Turk): `format ascii 1.0`, `binary_little_endian 1.0` or `binary_big_endian 1.0`. The
// `vertex` element needs properties x, y, z of any numeric type (char … double, also spelled
// int8 … float64); the `face` element needs a list property `vertex_indices` (or `vertex_index`)
// with an integer count type and an integer index type. Every other property and element is
// skipped by its size (lists by their count); `comment` and `obj_info` lines are ignored. A file
// without a face element is an error (a point cloud is not a mesh). In ASCII files each element
// instance is one line.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "isect/io/error.h"
#include "isect/primitives.h"

namespace isect::io {

/// Loads an OFF file (see the file comment). Throws InputError.
Mesh load_off(const std::filesystem::path& path);
/// Loads a Wavefront OBJ file (see the file comment). Throws InputError.
Mesh load_obj(const std::filesystem::path& path);
/// Loads a PLY file, ASCII or binary of either byte order (see the file comment). Throws InputError.
Mesh load_ply(const std::filesystem::path& path);
/// Loads a mesh by its extension: .off, .obj or .ply in any case. Another extension is an error.
Mesh load_mesh(const std::filesystem::path& path);

/// The loaders on bytes already in memory; `file` names the source in error messages.
Mesh parse_off(std::string_view bytes, std::string_view file);
Mesh parse_obj(std::string_view bytes, std::string_view file);
Mesh parse_ply(std::string_view bytes, std::string_view file);

/// Directory of the CGAL demo meshes (`…/data/meshes`, holding bunny00.off, armadillo.off, …)
/// that scripts/fetch-meshes.sh unpacks: `$ISECT_MESH_CACHE/data/meshes` when that variable is set
/// and not empty, else `${XDG_CACHE_HOME:-$HOME/.cache}/isect/cgal/data/meshes`. nullopt when
/// the directory does not exist (the script has not been run on this machine).
std::optional<std::string> cgal_mesh_dir();

}  // namespace isect::io
