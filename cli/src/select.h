// cli/src/select.h — the `--kernel` and `--isa` lists shared by the subcommands: one ISA, `auto`, `all`, or a
// comma list of them.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "isect/dispatch.h"

namespace isect::cli {

struct IsaSelection {
  std::vector<Isa> isas;     ///< supported ISAs to run, in kAllIsas order, without repeats
  std::vector<Isa> skipped;  ///< ISAs that `all` would name but this CPU or build cannot run
};

/// Parses `text` for option `option`: `auto` is best_isa(), `all` every supported ISA (the others
/// go to `skipped`), a name is that ISA. A named ISA this CPU cannot run is a UsageError, since
/// asking for it by name and getting nothing would hide the gap.
IsaSelection select_isas(std::string_view option, std::string_view text);

/// `--kernel` lists: variant names, family names or `all`; registry order without repeats.
/// Throws UsageError naming an unknown item.
std::vector<const Variant*> select_kernels(std::string_view text);

/// "scalar, sse4, avx2": the supported ISAs, for messages.
std::string supported_isa_list();

/// "scalar, sse4, avx2 and avx512" style list of every ISA name, for messages.
std::string all_isa_names();

}  // namespace isect::cli
