// isect/io/scene_json.h — scenes as JSON.
//
//   {"primitives": [
//     {"type": "box",  "lo": [x, y, z], "hi": [x, y, z]},
//     {"type": "obb",  "center": [x, y, z], "half": [x, y, z], "axes": [[…], […], […]]},
//     {"type": "grid", "lo": [x, y, z], "hi": [x, y, z], "cells": [nx, ny, nz]},
//     {"type": "triangle", "v": [[x, y, z], [x, y, z], [x, y, z]]},
//     {"type": "quad", "v": [[x, y, z], [x, y, z], [x, y, z], [x, y, z]]},
//     {"type": "sphere", "center": [x, y, z], "radius": r},
//     {"type": "disk", "center": [x, y, z], "normal": [x, y, z], "radius": r},
//     {"type": "plane", "normal": [x, y, z], "offset": d},
//     {"type": "cylinder", "p0": [x, y, z], "p1": [x, y, z], "radius": r, "caps": true},
//     {"type": "ellipsoid", "center": [x, y, z], "radii": [a, b, c], "rotation": [[…], […], […]]},
//     {"type": "cone", "p0": [x, y, z], "r0": r0, "p1": [x, y, z], "r1": r1, "caps": true},
//     {"type": "quadric", "coefficients": [A, B, C, D, E, F, G, H, I, J], "lo": [x, y, z], "hi": [x, y, z]},
//     {"type": "mesh", "file": "bunny.off", "transform": {"scale": 2, "translate": [x, y, z]}},
//     {"type": "mesh", "vertices": [[x, y, z], …], "faces": [[i, j, k], …], "transform": [[…] × 4]}]}
//
// Primitive ids are array indices. A float may be a JSON number or a string holding a decimal or
// hex float ("0x1.8p+1"); JSON numbers are rounded to float directly from their text (never via
// double); JSON integers are exact or rounded once, and have no negative zero (`-0` reads as +0;
// write `-0.0` or "-0"). Strict: unknown or duplicate keys, unknown types, missing fields, wrong array sizes,
// non-finite values, a zero disk or plane normal, a negative disk, cylinder, ellipsoid or cone radius, a
// cylinder or cone axis of zero length (p0 == p1) or beyond the float range, a `caps` that is not a
// boolean, cells outside 1 … 2^20 per axis (or more than 2^31−1 cells in all), OBB axes
// (obb.axes[i] is the i-th column of Obb::axes) that are not orthonormal to 1e-5 and an ellipsoid
// rotation (row-major; row i is the direction of semi-axis i, radius radii[i], and becomes
// Ellipsoid::axes[i]) that is not orthonormal to 1e-5, quadric coefficients (Quadric::coef order)
// that are not 10 or whose A … I are all zero, and a quadric box with hi < lo on an axis are errors.
// Primitives that are well-formed but degenerate (a box with lo > hi, an OBB with a negative
// half-extent, a grid with lo ≥ hi) are accepted: every ray misses them (primitives.h); so are
// collinear triangles and quads, mesh faces with repeated vertices, spheres of radius ≤ 0, disks
// and cylinders of radius 0, ellipsoids with a zero radius, and cones with both radii 0.
//
// Triangles and quads follow primitives.h (v0, v1, v2[, v3]). A mesh is one primitive whose faces
// are its sub-indices: either `file`, an OFF, OBJ or PLY file (mesh_io.h; chosen by extension)
// whose relative path starts at the scene file's directory, or inline `vertices` and `faces`
// (0-based indices, polygons of ≥ 3 vertices fan-triangulated as the file loaders do). Errors
// inside a mesh file are reported as `SCENE: primitives[i].file: MESHFILE:LINE: message`.
// The optional `transform` is either a 4×4 row-major matrix whose last row is exactly 0 0 0 1
// (p' = A·p + t, t the last column), or {"scale": s or [sx, sy, sz], "translate": [tx, ty, tz]}
// (p' = s·p + t; either key may be left out). Its entries are scene floats; every vertex is
// transformed in double and rounded to float once; a vertex that leaves the float range is an
// error.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "isect/io/error.h"
#include "isect/io/float_text.h"
#include "isect/scene.h"

namespace isect::io {

/// Largest grid cell count per axis a scene file may ask for.
inline constexpr int kMaxGridCellsPerAxis = 1 << 20;
/// Largest |a_i · a_j − δ_ij| accepted for OBB axes.
inline constexpr double kOrthonormalTolerance = 1e-5;

/// Parses scene JSON; `file` names the source in error messages. Relative mesh paths start at
/// `mesh_dir`, by default the directory part of `file` (the current directory for "<stdin>" or a
/// bare name). Throws InputError.
Scene parse_scene_json(std::string_view text, std::string_view file,
                       const std::optional<std::filesystem::path>& mesh_dir = std::nullopt);

/// Reads and parses a scene file ("-" reads standard input). Throws InputError.
Scene read_scene_json(const std::filesystem::path& path);

/// The scene as JSON that parse_scene_json reads back to the same floats, primitives in id order.
/// kShortest writes JSON numbers; kHex writes hex-float strings. A mesh (triangles with a
/// sub-index) is written inline, its faces in sub-index order, vertices shared where their bits
/// are equal; a scene that came from a mesh file reads back with the same ids, subs and floats.
std::string format_scene_json(const Scene& scene, FloatFormat format = FloatFormat::kShortest);

}  // namespace isect::io
