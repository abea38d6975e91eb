// Command-line parsing for every subcommand.
#include "args.h"

#include <algorithm>
#include <limits>

namespace isect::cli {

Args::Args(std::string_view command, std::span<const OptionSpec> specs, std::span<const std::string_view> argv,
           std::string_view operands) {
  const std::string see = " (see 'isect " + std::string(command) + " --help')";
  bool options_done = false;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string_view arg = argv[i];
    if (!options_done && (arg == "--help" || arg == "-h")) {
      help_ = true;
      return;
    }
    if (!options_done && arg == "--" && !operands.empty()) {
      options_done = true;
      continue;
    }
    if (options_done || arg.size() < 3 || arg.substr(0, 2) != "--") {
      if (operands.empty()) throw UsageError("unexpected argument '" + std::string(arg) + "'" + see);
      operands_.emplace_back(arg);
      continue;
    }
    const std::size_t eq = arg.find('=');
    const std::string_view name = arg.substr(0, eq);
    const auto spec = std::find_if(specs.begin(), specs.end(), [&](const OptionSpec& s) { return s.name == name; });
    if (spec == specs.end()) throw UsageError("unknown option '" + std::string(name) + "'" + see);
    if (values_.count(std::string(name))) throw UsageError(std::string(name) + ": given more than once");
    std::string value;
    if (spec->value_name.empty()) {
      if (eq != std::string_view::npos) throw UsageError(std::string(name) + ": takes no value");
    } else if (eq != std::string_view::npos) {
      value = std::string(arg.substr(eq + 1));
    } else {
      // A following option is not a value: "--out --hex" forgot the file name.
      if (i + 1 >= argv.size() || (argv[i + 1].size() > 1 && argv[i + 1].substr(0, 2) == "--"))
        throw UsageError(std::string(name) + ": missing value " + std::string(spec->value_name));
      value = std::string(argv[++i]);
    }
    values_[std::string(name)] = std::move(value);
  }
  for (const OptionSpec& s : specs)
    if (s.required && !has(s.name)) throw UsageError(std::string(s.name) + ": required option missing" + see);
}

std::optional<std::string_view> Args::value(std::string_view name) const {
  const auto it = values_.find(std::string(name));
  if (it == values_.end()) return std::nullopt;
  return std::string_view(it->second);
}

std::string_view Args::value_or(std::string_view name, std::string_view fallback) const {
  const auto v = value(name);
  return v ? *v : fallback;
}

std::string format_help(std::string_view usage, std::string_view description, std::span<const OptionSpec> specs) {
  std::string out = "usage: " + std::string(usage) + "\n\n" + std::string(description) + "\n";
  if (!specs.empty()) out += "\noptions:\n";
  std::size_t width = 0;
  for (const OptionSpec& s : specs) width = std::max(width, s.name.size() + 1 + s.value_name.size());
  for (const OptionSpec& s : specs) {
    std::string left(s.name);
    if (!s.value_name.empty()) {
      left += ' ';
      left += s.value_name;
    }
    left.resize(width, ' ');
    out += "  " + left + "  " + std::string(s.help) + (s.required ? " (required)" : "") + "\n";
  }
  out += "  --help" + std::string(width > 6 ? width - 6 : 0, ' ') + "  this text\n";
  return out;
}

std::vector<std::string_view> split_list(std::string_view option, std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::size_t len = comma == std::string_view::npos ? std::string_view::npos : comma - start;
    const std::string_view item = text.substr(start, len);
    if (item.empty()) throw UsageError(std::string(option) + ": empty item in list '" + std::string(text) + "'");
    out.push_back(item);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::optional<std::string_view> output_file_option(const Args& args, std::string_view name) {
  const auto v = args.value(name);
  if (v && v->empty()) throw UsageError(std::string(name) + ": empty file name");
  if (v && *v == "-") throw UsageError(std::string(name) + ": '-' is not allowed here, stdout gets the table");
  return v;
}

std::uint64_t parse_integer(std::string_view option, std::string_view text, std::uint64_t lo, std::uint64_t hi) {
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string here.
  std::string shown(1, '\'');
  shown.append(text.substr(0, 40));
  shown.append(text.size() > 40 ? "...'" : "'");
  std::string range(" (expected an integer from ");
  range.append(std::to_string(lo)).append(" to ").append(std::to_string(hi)).append(")");
  if (text.empty()) throw UsageError(std::string(option) + ": empty value" + range);
  std::uint64_t n = 0;
  for (char c : text) {
    if (c < '0' || c > '9') throw UsageError(std::string(option) + ": " + shown + " is not an integer" + range);
    const std::uint64_t d = static_cast<std::uint64_t>(c - '0');
    if (n > (std::numeric_limits<std::uint64_t>::max() - d) / 10)
      throw UsageError(std::string(option) + ": " + shown + " is out of range" + range);
    n = n * 10 + d;
  }
  if (n < lo || n > hi) throw UsageError(std::string(option) + ": " + shown + " is out of range" + range);
  return n;
}

}  // namespace isect::cli
