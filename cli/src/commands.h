// cli/src/commands.h — what a subcommand is. The table of subcommands is kCommands in main.cpp.
//
// To add a subcommand: write `int run_NAME(const Args&)` and its options in cli/src/NAME.cpp,
// declare them here, and add one row to kCommands. main() handles --help, unknown options and the
// mapping of errors to exit codes (UsageError and io::InputError → 2, anything else → 1).
#pragma once

#include <span>
#include <string_view>

#include "args.h"

namespace isect::cli {

struct Command {
  std::string_view name;
  std::string_view summary;      ///< one line for `isect --help`
  std::string_view usage;        ///< "isect trace --scene FILE --rays FILE [options]"
  std::string_view description;  ///< a paragraph for `isect NAME --help`
  std::span<const OptionSpec> options;
  int (*run)(const Args& args);
  std::string_view operands;     ///< name of the positional arguments ("FILE"); empty: none allowed
};

extern const Command kListCommand;
extern const Command kTraceCommand;
extern const Command kFuzzCommand;
extern const Command kLeaksCommand;
extern const Command kMergeCommand;
extern const Command kBenchCommand;
extern const Command kReportCommand;
extern const Command kTradeoffCommand;

}  // namespace isect::cli
