// ISA lists for the campaign and benchmark commands (select.h).
#include "select.h"

#include <algorithm>
#include <string>

#include "args.h"

namespace isect::cli {

std::string supported_isa_list() {
  std::string s;
  for (Isa isa : kAllIsas)
    if (isa_supported(isa)) s += (s.empty() ? "" : ", ") + std::string(isa_name(isa));
  return s;
}

std::string all_isa_names() {
  std::string s;
  for (Isa isa : kAllIsas) s += std::string(isa_name(isa)) + ", ";
  return s + "auto or all";
}

// Variants in registry order without repeats, whatever order and overlap the list has.
std::vector<const Variant*> select_kernels(std::string_view text) {
  std::vector<bool> want(variants().size(), false);
  for (std::string_view item : split_list("--kernel", text)) {
    bool matched = false;
    for (std::size_t i = 0; i < variants().size(); ++i) {
      const Variant& v = variants()[i];
      if (item == "all" || v.name == item || v.family == item) {
        want[i] = true;
        matched = true;
      }
    }
    if (!matched)
      throw UsageError("--kernel: unknown kernel or family '" + std::string(item) + "' (see 'isect list')");
  }
  std::vector<const Variant*> out;
  for (std::size_t i = 0; i < variants().size(); ++i)
    if (want[i]) out.push_back(&variants()[i]);
  return out;
}

IsaSelection select_isas(std::string_view option, std::string_view text) {
  bool want[kIsaCount] = {};
  bool all = false;
  for (std::string_view item : split_list(option, text)) {
    if (item == "all") {
      all = true;
    } else if (item == "auto") {
      want[static_cast<int>(best_isa())] = true;
    } else {
      const std::optional<Isa> isa = parse_isa(item);
      if (!isa)
        throw UsageError(std::string(option) + ": unknown ISA '" + std::string(item) + "' (expected " +
                         all_isa_names() + ")");
      if (!isa_supported(*isa))
        throw UsageError(std::string(option) + ": " + std::string(item) +
                         " is not supported on this CPU (supported: " + supported_isa_list() + ")");
      want[static_cast<int>(*isa)] = true;
    }
  }
  IsaSelection sel;
  for (Isa isa : kAllIsas) {
    if (all && !isa_supported(isa)) sel.skipped.push_back(isa);
    else if (all || want[static_cast<int>(isa)]) sel.isas.push_back(isa);
  }
  return sel;
}

}  // namespace isect::cli
