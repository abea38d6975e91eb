// `isect list`: the registered kernel variants, their contracts, and the ISAs this CPU runs.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>

#include "commands.h"
#include "isect/dispatch.h"
#include "output.h"

namespace isect::cli {
namespace {

constexpr OptionSpec kListOptions[] = {
    {"--json", "", "print JSON instead of a table"},
};

// ISAs a variant can actually run here: built into the library and supported by the CPU.
std::vector<Isa> runnable_isas(const Variant& v) {
  std::vector<Isa> out;
  for (Isa isa : kAllIsas)
    if (v.trace[static_cast<int>(isa)] != nullptr && isa_supported(isa)) out.push_back(isa);
  return out;
}

std::string yes_no(bool b) { return b ? "yes" : "no"; }

std::string list_text() {
  std::string out = "ISAs on this CPU:";
  for (Isa isa : kAllIsas)
    if (isa_supported(isa)) {
      out += ' ';
      out += isa_name(isa);
    }
  out += " (best: " + std::string(isa_name(best_isa())) + ")\n";
  if (variants().empty()) return out + "no kernel variants registered\n";
  out += "\n";
  for (const Variant& v : variants()) {
    std::string isas;
    for (Isa isa : runnable_isas(v)) {
      if (!isas.empty()) isas += ',';
      isas += isa_name(isa);
    }
    char ulp[32];
    if (v.contract.max_ulp < 0) std::snprintf(ulp, sizeof ulp, "none");
    else std::snprintf(ulp, sizeof ulp, "%g", v.contract.max_ulp);
    out += v.name;
    if (v.is_default) {
      out += "  (default for ";
      out += primitive_name(v.primitive);
      out += ")";
    }
    out += "\n";
    out += "  family " + std::string(v.family) + ", primitive " + std::string(primitive_name(v.primitive)) +
           ", ISAs " + (isas.empty() ? std::string("none") : isas) + "\n";
    out += "  never_false_miss " + yes_no(v.contract.never_false_miss) + ", never_false_hit " +
           yes_no(v.contract.never_false_hit) + ", max_ulp " + ulp + ", isa_identical " +
           yes_no(v.contract.isa_identical) + "\n";
    if (!v.contract.text.empty()) out += "  " + std::string(v.contract.text) + "\n";
  }
  return out;
}

std::string list_json() {
  nlohmann::ordered_json isas = nlohmann::ordered_json::array();
  for (Isa isa : kAllIsas)
    isas.push_back({{"name", isa_name(isa)}, {"width", width_of(isa)}, {"supported", isa_supported(isa)}});
  nlohmann::ordered_json vs = nlohmann::ordered_json::array();
  for (const Variant& v : variants()) {
    nlohmann::ordered_json runnable = nlohmann::ordered_json::array();
    for (Isa isa : runnable_isas(v)) runnable.push_back(isa_name(isa));
    nlohmann::ordered_json contract = {
        {"never_false_miss", v.contract.never_false_miss},
        {"never_false_hit", v.contract.never_false_hit},
        {"max_ulp",
         v.contract.max_ulp < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v.contract.max_ulp)},
        {"isa_identical", v.contract.isa_identical},
        {"text", v.contract.text},
    };
    vs.push_back({{"name", v.name},
                  {"family", v.family},
                  {"primitive", primitive_name(v.primitive)},
                  {"default", v.is_default},
                  {"contract", contract},
                  {"isas", runnable}});
  }
  nlohmann::ordered_json doc = {{"isas", isas}, {"best_isa", isa_name(best_isa())}, {"variants", vs}};
  return doc.dump(2) + "\n";
}

int run_list(const Args& args) {
  write_output(std::nullopt, args.has("--json") ? list_json() : list_text());
  return kExitOk;
}

}  // namespace

const Command kListCommand = {
    "list",
    "list the kernel variants, their contracts and the ISAs this CPU supports",
    "isect list [--json]",
    "Lists every registered kernel variant: name, family, primitive type, whether it is the default\n"
    "for its type, its contract, and the ISAs it can run on this CPU.\n"
    "In JSON, max_ulp is null when the variant promises no bound.",
    kListOptions,
    run_list,
    {},
};

}  // namespace isect::cli
