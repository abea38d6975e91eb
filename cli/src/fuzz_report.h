// cli/src/fuzz_report.h — how `isect fuzz` and `isect merge` show a campaign report: the summary
// table and the first failing cases of every broken cell on stdout, the JSON document in a file,
// and the exit code (0 every contract held, 1 some contract broken).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "isect/campaign/fuzz.h"

namespace isect::cli {

/// summary_table() followed, for each cell whose contract is broken, by its first failing cases
/// (hex floats, ready to freeze as regression tests) and a last line saying whether all held.
std::string fuzz_text(const campaign::FuzzReport& report);

/// Writes the JSON document to `json_path` (when given; all or nothing) and then the text to
/// stdout, so a failed write leaves no output at all. Returns kExitOk or kExitFailure (some contract
/// broken). Throws std::runtime_error when a write fails.
int emit_fuzz_report(const campaign::FuzzReport& report, const std::optional<std::string_view>& json_path);

}  // namespace isect::cli
