// isect/io/scene_json.h — scenes as JSON.
//
//   {"primitives": [
//     {"type": "box",  "lo": [x, y, z], "hi": [x, y, z]},
//     {"type": "obb",  "center": [x, y, z], "half": [x, y, z], "axes": [[…], […], […]]},
//     {"type": "grid", "lo": [x, y, z], "hi": [x, y, z], "cells": [nx, ny, nz]}]}
//
// Primitive ids are array indices. A float may be a JSON number or a string holding a decimal or
// hex float ("0x1.8p+1"); JSON numbers are rounded to float directly from their text (never via
// double); JSON integers are exact or rounded once, and have no negative zero (`-0` reads as +0;
// write `-0.0` or "-0"). Strict: unknown or duplicate keys, unknown types, missing fields, wrong array sizes,
// non-finite values, cells outside 1 … 2^20 per axis (or more than 2^31−1 cells in all) and OBB
// axes (obb.axes[i] is the i-th column of Obb::axes) that are not orthonormal to 1e-5 are errors.
// Primitives that are well-formed but degenerate (a box with lo > hi, an OBB with a negative
// half-extent, a grid with lo ≥ hi) are accepted: every ray misses them (primitives.h).
#pragma once

#include <filesystem>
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

/// Parses scene JSON; `file` names the source in error messages. Throws InputError.
Scene parse_scene_json(std::string_view text, std::string_view file);

/// Reads and parses a scene file ("-" reads standard input). Throws InputError.
Scene read_scene_json(const std::filesystem::path& path);

/// The scene as JSON that parse_scene_json reads back to the same floats, primitives in id order.
/// kShortest writes JSON numbers; kHex writes hex-float strings.
std::string format_scene_json(const Scene& scene, FloatFormat format = FloatFormat::kShortest);

}  // namespace isect::io
