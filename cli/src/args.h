// cli/src/args.h — the command-line parser every subcommand uses, and the errors that end in exit 2.
//
// Options are `--name VALUE`, `--name=VALUE` or bare `--name` flags; each may appear once. A
// command that names its operands (Command::operands, e.g. `FILE...`) also takes positional
// arguments, in any place between the options; after `--` every argument is an operand. `--help` /
// `-h` anywhere asks for the command's help.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace isect::cli {

/// Bad command-line usage or bad input: one line on stderr, exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exit codes of every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  ///< the input was fine but the work failed (cannot write, …)
inline constexpr int kExitUsage = 2;    ///< bad flags, bad values, bad input files

struct OptionSpec {
  std::string_view name;        ///< with the dashes: "--scene"
  std::string_view value_name;  ///< e.g. "FILE"; empty for a flag that takes no value
  std::string_view help;        ///< one line
  bool required = false;
};

/// Parsed options of one subcommand.
class Args {
 public:
  /// Throws UsageError naming the offending argument; `command` is used in messages. Positional
  /// arguments are accepted only when `operands` (their name for messages, e.g. "FILE") is not empty.
  Args(std::string_view command, std::span<const OptionSpec> specs, std::span<const std::string_view> argv,
       std::string_view operands = {});

  bool help_requested() const { return help_; }
  bool has(std::string_view name) const { return values_.count(std::string(name)) != 0; }
  /// The value of an option, or nullopt when it was not given.
  std::optional<std::string_view> value(std::string_view name) const;
  /// The value, or `fallback` when not given.
  std::string_view value_or(std::string_view name, std::string_view fallback) const;
  /// Positional arguments, in the order given.
  const std::vector<std::string>& operands() const { return operands_; }

 private:
  bool help_ = false;
  std::vector<std::string> operands_;
  std::map<std::string, std::string> values_;
};

/// Help text: usage line, description, and one line per option.
std::string format_help(std::string_view usage, std::string_view description, std::span<const OptionSpec> specs);

/// Splits "a,b,c" at commas; throws UsageError (naming `option`) on an empty item.
std::vector<std::string_view> split_list(std::string_view option, std::string_view text);

/// The file named by option `name`, or nullopt when not given; an empty name or "-" (stdout is
/// taken by the table these options accompany) is a UsageError.
std::optional<std::string_view> output_file_option(const Args& args, std::string_view name);

/// A decimal integer in [lo, hi] (no sign, no blanks); throws UsageError naming `option` otherwise.
std::uint64_t parse_integer(std::string_view option, std::string_view text, std::uint64_t lo, std::uint64_t hi);

}  // namespace isect::cli
