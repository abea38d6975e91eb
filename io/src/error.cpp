// InputError construction; every message is forced onto one line.
#include "isect/io/error.h"

#include <cstdio>

namespace isect::io {

namespace {

// A stray newline inside a message would split what the user sees into two unrelated lines; other
// control bytes that reach a message from the input (a name in a PLY header, the byte a JSON
// syntax error quotes) are escaped as printable() does: a NUL would cut what() short, a vertical
// tab or form feed breaks the line for many tools.
std::string one_line(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '\n' || c == '\r') {
      out.push_back(' ');
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace

InputError::InputError(const std::string& full, std::string_view message)
    : std::runtime_error(one_line(full)), message_(one_line(message)) {}

InputError InputError::at_line(std::string_view file, std::size_t line, std::string_view message) {
  return InputError(std::string(file) + ":" + std::to_string(line) + ": " + std::string(message), message);
}

InputError InputError::at_column(std::string_view file, std::size_t line, std::size_t column,
                                 std::string_view message) {
  return InputError(std::string(file) + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                        std::string(message),
                    message);
}

InputError InputError::at_field(std::string_view file, std::string_view field, std::string_view message) {
  return InputError(std::string(file) + ": " + std::string(field) + ": " + std::string(message), message);
}

InputError InputError::at_file(std::string_view file, std::string_view message) {
  return InputError(std::string(file) + ": " + std::string(message), message);
}

std::string printable(std::string_view text, std::size_t max_len) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= max_len) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out.push_back(static_cast<char>(c));
    }
  }
  return out;
}

}  // namespace isect::io
