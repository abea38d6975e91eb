// Text and JSON output of a campaign report (fuzz_report.h).
#include "fuzz_report.h"

#include "args.h"
#include "output.h"

namespace isect::cli {

std::string fuzz_text(const campaign::FuzzReport& report) {
  std::string out = campaign::summary_table(report);
  std::size_t broken = 0;
  for (const campaign::CellResult& c : report.cells) {
    if (c.contract_held()) continue;
    ++broken;
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string chains.
    out.append("\nfirst failing cases of ").append(c.kernel).append(" ").append(c.isa).append(" ").append(c.dist);
    out.append(" (seed ").append(std::to_string(c.seed)).append("):\n");
    if (c.first_failures.empty()) out.append("  (none recorded)\n");
    for (const auto& [index, what] : c.first_failures)
      out.append("  case ").append(std::to_string(index)).append(": ").append(what).append("\n");
  }
  out.append("\n").append(std::to_string(report.cells.size())).append(" cells, seed ");
  out.append(std::to_string(report.seed)).append(", ").append(std::to_string(report.rays)).append(" rays per cell");
  if (report.shards > 1)
    out.append(", shard ").append(std::to_string(report.shard)).append("/").append(std::to_string(report.shards));
  if (broken == 0) out.append(": every contract held\n");
  else out.append(": ").append(std::to_string(broken)).append(" with a broken contract\n");
  return out;
}

int emit_fuzz_report(const campaign::FuzzReport& report, const std::optional<std::string_view>& json_path) {
  const std::string text = fuzz_text(report);
  if (json_path) write_output(json_path, campaign::to_json(report).dump(1) + "\n");
  write_output(std::nullopt, text);
  return report.all_held() ? kExitOk : kExitFailure;
}

}  // namespace isect::cli
