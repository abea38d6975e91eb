// parser_check.h — what every parser target asserts: any input gives a result or an
// isect::io::InputError whose message is one line that starts with the source name. "One line"
// is taken strictly: no control byte at all (error.h promises a single line and printable()
// escapes control bytes; a NUL would cut what() short, a vertical tab or form feed splits lines
// for many tools, an escape byte reaches the terminal).
//
// Any other exception (std::bad_alloc, std::out_of_range, a JSON library exception, …) is a
// finding, as are crashes, sanitizer reports, hangs (libFuzzer -timeout) and allocations beyond
// -malloc_limit_mb (scripts/fuzz-long.sh sets both).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include "isect/io/error.h"

namespace isect::fuzz {

[[noreturn]] inline void parser_violation(const char* target, const std::string& what) {
  std::fprintf(stderr, "%s: %s\n", target, what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Calls parse(bytes) and then check(result) on success; enforces the error contract on failure.
/// `source` is the name the parser is given for the input (every message must start with it).
template <class Parse, class Check>
void check_parser(const std::uint8_t* data, std::size_t size, const char* target, std::string_view source, Parse&& parse,
                  Check&& check) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    auto result = parse(bytes);
    check(result);
    return;
  } catch (const io::InputError& e) {
    // message() is the whole text as a std::string: a NUL inside it, which would cut what() short,
    // is caught here too.
    const std::string_view w = e.what();
    for (char ch : e.message())
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
        parser_violation(target, "InputError message with a control byte (not one plain line): " +
                                     io::printable(std::string(w) + " [message: " + e.message() + "]", 400));
    if (w.substr(0, source.size()) != source || w.size() <= source.size() || w[source.size()] != ':')
      parser_violation(target, "InputError message does not start with '" + std::string(source) + ":': " + io::printable(w, 400));
    return;
  } catch (const std::exception& e) {
    parser_violation(target, std::string("exception other than InputError: ") + io::printable(e.what(), 400));
  }
}

}  // namespace isect::fuzz
