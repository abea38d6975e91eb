// `isect merge`: combines the JSON reports of the shards of one campaign (`isect fuzz --shard i/n`)
// into the report of the whole campaign, prints its summary table and writes it with --json.
//
// Every file is read and checked, and the shards are checked against each other, before anything
// is printed. Errors name the file and, inside it, the field (`cells[3].false_hits`).
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "commands.h"
#include "fuzz_report.h"
#include "isect/campaign/fuzz.h"
#include "isect/io/error.h"
#include "output.h"

namespace isect::cli {
namespace {

constexpr OptionSpec kMergeOptions[] = {
    {"--json", "FILE", "write the merged JSON report here (replaced only on success)"},
};

using nlohmann::json;

enum class Kind { kString, kUnsigned, kInteger, kBool, kArray, kObject };

bool is(const json& v, Kind k) {
  switch (k) {
    case Kind::kString: return v.is_string();
    case Kind::kUnsigned: return v.is_number_unsigned();
    case Kind::kInteger: return v.is_number_integer();
    case Kind::kBool: return v.is_boolean();
    case Kind::kArray: return v.is_array();
    case Kind::kObject: return v.is_object();
  }
  return false;
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::kString: return "a string";
    case Kind::kUnsigned: return "a non-negative integer";
    case Kind::kInteger: return "an integer";
    case Kind::kBool: return "true or false";
    case Kind::kArray: return "an array";
    case Kind::kObject: return "an object";
  }
  return "?";
}

struct FieldKind {
  const char* name;
  Kind kind;
};

// Types of the fields campaign::to_json writes. Only fields that are present are checked here: a
// missing one is reported by report_from_json, which knows which fields it needs, and this table
// exists only so a wrong type is reported with its field name rather than as a bare type error.
constexpr FieldKind kTopFields[] = {
    {"format", Kind::kString}, {"seed", Kind::kUnsigned}, {"rays", Kind::kUnsigned},
    {"shard", Kind::kInteger}, {"shards", Kind::kInteger}, {"all_held", Kind::kBool},
    {"cells", Kind::kArray},
};
constexpr FieldKind kCellFields[] = {
    {"kernel", Kind::kString},
    {"isa", Kind::kString},
    {"dist", Kind::kString},
    {"rays", Kind::kUnsigned},
    {"seed", Kind::kUnsigned},
    {"invalid_rays", Kind::kUnsigned},
    {"reference_hits", Kind::kUnsigned},
    {"false_hits", Kind::kUnsigned},
    {"false_misses", Kind::kUnsigned},
    {"status_errors", Kind::kUnsigned},
    {"bad_t", Kind::kUnsigned},
    {"normal_mismatches", Kind::kUnsigned},
    {"ulp_histogram", Kind::kObject},
    {"isa_mismatches", Kind::kUnsigned},
    {"isa_compared", Kind::kBool},
    {"embree_compared", Kind::kUnsigned},
    {"embree_mismatches", Kind::kUnsigned},
    {"embree_sided", Kind::kObject},
    {"embree_unrepresentable", Kind::kUnsigned},
    {"broken", Kind::kArray},
    {"first_failures", Kind::kArray},
};
constexpr FieldKind kHistogramFields[] = {{"bins", Kind::kArray}, {"count", Kind::kUnsigned}, {"max", Kind::kInteger}};
constexpr FieldKind kSidedFields[] = {{"reference_with_kernel", Kind::kUnsigned},
                                      {"reference_with_embree", Kind::kUnsigned}};
constexpr FieldKind kFailureFields[] = {{"case", Kind::kUnsigned}, {"what", Kind::kString}};

template <std::size_t N>
void check_fields(const std::string& file, const std::string& path, const json& o, const FieldKind (&fields)[N]) {
  if (!o.is_object()) throw io::InputError::at_field(file, path.empty() ? "(document)" : path, "expected an object");
  for (const FieldKind& f : fields) {
    const auto it = o.find(f.name);
    if (it != o.end() && !is(*it, f.kind))
      throw io::InputError::at_field(file, (path.empty() ? "" : path + ".") + f.name,
                                     std::string("expected ") + kind_name(f.kind));
  }
}

void check_shape(const std::string& file, const json& j) {
  check_fields(file, "", j, kTopFields);
  const auto cells = j.find("cells");
  if (cells == j.end()) return;
  for (std::size_t k = 0; k < cells->size(); ++k) {
    const std::string at = "cells[" + std::to_string(k) + "]";
    const json& c = (*cells)[k];
    check_fields(file, at, c, kCellFields);
    if (c.contains("ulp_histogram")) {
      const json& h = c["ulp_histogram"];
      check_fields(file, at + ".ulp_histogram", h, kHistogramFields);
      if (h.contains("bins"))
        for (std::size_t b = 0; b < h["bins"].size(); ++b) {
          const json& bin = h["bins"][b];
          if (!bin.is_array() || bin.size() != 2 || !bin[0].is_number_unsigned() || !bin[1].is_number_unsigned())
            throw io::InputError::at_field(file, at + ".ulp_histogram.bins[" + std::to_string(b) + "]",
                                           "expected [bin, count], two non-negative integers");
        }
    }
    if (c.contains("embree_sided")) check_fields(file, at + ".embree_sided", c["embree_sided"], kSidedFields);
    if (c.contains("broken"))
      for (std::size_t b = 0; b < c["broken"].size(); ++b)
        if (!c["broken"][b].is_string())
          throw io::InputError::at_field(file, at + ".broken[" + std::to_string(b) + "]", "expected a string");
    if (c.contains("first_failures"))
      for (std::size_t f = 0; f < c["first_failures"].size(); ++f)
        check_fields(file, at + ".first_failures[" + std::to_string(f) + "]", c["first_failures"][f], kFailureFields);
  }
}

// 1-based line and column of byte `offset`, for JSON syntax errors.
std::pair<std::size_t, std::size_t> line_column(const std::string& text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column > 1 ? column - 1 : 1};
}

campaign::FuzzReport read_report(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw io::InputError::at_file(file, "is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw io::InputError::at_file(file, "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw io::InputError::at_file(file, "cannot read file");
  const std::string text = ss.str();
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    const auto [line, column] = line_column(text, e.byte);
    // nlohmann's text repeats the position; keep the part after "syntax error".
    std::string what = e.what();
    const std::size_t p = what.find("syntax error");
    throw io::InputError::at_column(file, line, column,
                                    "JSON syntax error: " + (p == std::string::npos ? what : what.substr(p)));
  }
  check_shape(file, j);
  try {
    campaign::FuzzReport r = campaign::report_from_json(j);
    if (r.shards < 1) throw io::InputError::at_field(file, "shards", "must be at least 1");
    if (r.shard < 0 || r.shard >= r.shards)
      throw io::InputError::at_field(file, "shard", "must be from 0 to " + std::to_string(r.shards - 1));
    for (std::size_t k = 0; k < r.cells.size(); ++k)
      if (find_variant(r.cells[k].kernel) == nullptr)
        throw io::InputError::at_field(file, "cells[" + std::to_string(k) + "].kernel",
                                       "unknown kernel '" + io::printable(r.cells[k].kernel) + "' (see 'isect list')");
    return r;
  } catch (const io::InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw io::InputError::at_file(file, e.what());
  }
}

using CellKey = std::tuple<std::string, std::string, std::string>;

std::set<CellKey> cell_keys(const std::string& file, const campaign::FuzzReport& r) {
  std::set<CellKey> keys;
  for (std::size_t k = 0; k < r.cells.size(); ++k) {
    const campaign::CellResult& c = r.cells[k];
    if (!keys.emplace(c.kernel, c.isa, c.dist).second)
      throw io::InputError::at_field(file, "cells[" + std::to_string(k) + "]",
                                     "cell " + c.kernel + " " + c.isa + " " + c.dist + " appears twice");
  }
  return keys;
}

std::string shard_text(const campaign::FuzzReport& r) {
  return std::to_string(r.shard) + "/" + std::to_string(r.shards);
}

// The checks campaign::merge makes, and one it cannot (the same cells in every shard), made here
// first so the message can name the files involved.
void check_shards(const std::vector<std::string>& files, const std::vector<campaign::FuzzReport>& parts) {
  const campaign::FuzzReport& p0 = parts[0];
  const std::set<CellKey> keys0 = cell_keys(files[0], p0);
  std::map<int, std::size_t> given;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const campaign::FuzzReport& p = parts[i];
    if (p.seed != p0.seed || p.rays != p0.rays || p.shards != p0.shards)
      throw UsageError(files[i] + ": from a different campaign than " + files[0] + " (seed " + std::to_string(p.seed) +
                       ", " + std::to_string(p.rays) + " rays, " + std::to_string(p.shards) + " shards vs seed " +
                       std::to_string(p0.seed) + ", " + std::to_string(p0.rays) + " rays, " +
                       std::to_string(p0.shards) + " shards)");
    if (i > 0 && cell_keys(files[i], p) != keys0)
      throw UsageError(files[i] + ": from a different campaign than " + files[0] +
                       " (the kernels, ISAs or distributions differ)");
    const auto [it, fresh] = given.emplace(p.shard, i);
    if (!fresh)
      throw UsageError(files[i] + ": shard " + shard_text(p) + " is given twice (also " + files[it->second] + ")");
  }
  std::string missing;
  for (int s = 0; s < p0.shards; ++s)
    if (!given.count(s)) {
      if (!missing.empty()) missing += ", ";
      if (missing.size() > 60) {
        missing += "...";
        break;
      }
      missing += std::to_string(s);
    }
  if (!missing.empty()) {
    std::string have;
    for (std::size_t i = 0; i < parts.size() && i < 4; ++i) have += (i ? ", " : "") + files[i] + " = " + shard_text(parts[i]);
    if (parts.size() > 4) have += ", ...";
    throw UsageError("shard(s) " + missing + " of " + std::to_string(p0.shards) + " missing (given: " + have + ")");
  }
}

int run_merge(const Args& args) {
  const std::vector<std::string>& files = args.operands();
  if (files.empty()) throw UsageError("no report files given (usage: isect merge FILE... [--json OUT])");
  const auto json_path = output_file_option(args, "--json");
  std::vector<campaign::FuzzReport> parts;
  parts.reserve(files.size());
  for (const std::string& f : files) parts.push_back(read_report(f));
  check_shards(files, parts);
  campaign::FuzzReport merged;
  try {
    merged = campaign::merge(parts);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return emit_fuzz_report(merged, json_path);
}

}  // namespace

const Command kMergeCommand = {
    "merge",
    "combine the JSON reports of the shards of one fuzz campaign",
    "isect merge FILE... [--json OUT]",
    "Reads the reports written by 'isect fuzz --shard i/n --json FILE', one per shard, checks that\n"
    "they are every shard of one campaign exactly once, and merges them: the counts and ulp\n"
    "histograms add up exactly, so the result equals the unsharded run. Prints the summary table;\n"
    "exit 1 when a contract is broken, 2 on a bad file or a missing, repeated or foreign shard.",
    kMergeOptions,
    run_merge,
    "FILE",
};

}  // namespace isect::cli
