// isect/io/rays_csv.h — rays from CSV text.
//
// Format: one ray per line, `ox,oy,oz,dx,dy,dz` or `ox,oy,oz,dx,dy,dz,tnear,tfar`; every value a
// decimal or hex float (float_text.h); blanks around a value are ignored. tnear defaults to 0 and
// tfar to kMaxFloat. Lines that are blank or whose first non-blank character is `#` are skipped.
// The first other line may be a header, exactly `ox,oy,oz,dx,dy,dz` or
// `ox,oy,oz,dx,dy,dz,tnear,tfar`; after it (or after the first ray when there is no header) every
// ray has the same number of columns. inf and nan are accepted: such rays are well-formed input
// that the library reports as invalid (ray.h). CRLF line ends are accepted.
#pragma once

#include <filesystem>
#include <string_view>

#include "isect/io/error.h"
#include "isect/ray.h"

namespace isect::io {

/// Parses CSV text; `file` names the source in error messages. Throws InputError.
RayBatch parse_rays_csv(std::string_view text, std::string_view file);

/// Reads and parses a CSV file; "-" reads standard input. Throws InputError.
RayBatch read_rays_csv(const std::filesystem::path& path);

/// The whole of a file ("-" for standard input) as bytes. Throws InputError naming the file.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace isect::io
