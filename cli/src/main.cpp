// cli/src/main.cpp — entry point of `isect` and the one table of its subcommands.
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "args.h"
#include "commands.h"
#include "isect/io/error.h"

namespace isect::cli {
namespace {

// Every subcommand, in the order `isect --help` lists them.
const Command* const kCommands[] = {
    &kListCommand,
    &kTraceCommand,
    &kFuzzCommand,
    &kLeaksCommand,
    &kMergeCommand,
    &kBenchCommand,
    &kReportCommand,
    &kTradeoffCommand,
};

std::string main_help() {
  std::string out =
      "usage: isect COMMAND [options]\n"
      "       isect COMMAND --help\n"
      "       isect --help | --version\n\n"
      "SIMD ray-intersection kernels, cross-validated against Embree and an exact reference.\n\n"
      "commands:\n";
  for (const Command* c : kCommands) {
    std::string name(c->name);
    name.resize(8, ' ');
    out += "  " + name + "  " + std::string(c->summary) + "\n";
  }
  out += "\nexit codes: 0 success, 1 failure while working, 2 bad usage or bad input.\n";
  return out;
}

void print_error(std::string_view prefix, const char* message) {
  std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(prefix.size()), prefix.data(), message);
}

int run(int argc, char** argv) {
  std::vector<std::string_view> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fputs(main_help().c_str(), stderr);
    return kExitUsage;
  }
  if (args[0] == "--help" || args[0] == "-h") {
    std::fputs(main_help().c_str(), stdout);
    return kExitOk;
  }
  if (args[0] == "--version") {
    std::printf("isect %s\n", ISECT_VERSION);
    return kExitOk;
  }
  const Command* command = nullptr;
  for (const Command* c : kCommands)
    if (c->name == args[0]) command = c;
  if (command == nullptr) {
    std::string names;
    for (const Command* c : kCommands) names += (names.empty() ? "" : ", ") + std::string(c->name);
    const std::string what = args[0].substr(0, 2) == "--" ? "unknown option '" : "unknown command '";
    print_error("isect", (what + std::string(args[0]) + "' (commands: " + names + "; see 'isect --help')").c_str());
    return kExitUsage;
  }
  const std::string prefix = "isect " + std::string(command->name);
  try {
    const Args parsed(command->name, command->options, std::span(args).subspan(1), command->operands);
    if (parsed.help_requested()) {
      std::fputs(format_help(command->usage, command->description, command->options).c_str(), stdout);
      return kExitOk;
    }
    return command->run(parsed);
  } catch (const UsageError& e) {
    print_error(prefix, e.what());
    return kExitUsage;
  } catch (const io::InputError& e) {
    print_error(prefix, e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    print_error(prefix, e.what());
    return kExitFailure;
  }
}

}  // namespace
}  // namespace isect::cli

int main(int argc, char** argv) { return isect::cli::run(argc, argv); }
