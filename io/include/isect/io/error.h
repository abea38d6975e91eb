// isect/io/error.h — the one exception type every reader throws for bad input.
//
// what() is always a single line that starts with the place: `FILE:LINE: message` for text
// formats, `FILE:LINE:COLUMN: message` for JSON syntax errors (the column of the last character read, i.e. the end
// of the offending token), and `FILE: primitives[3].hi: message`
// for a JSON value that parses but is wrong. Callers print it as is.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace isect::io {

class InputError : public std::runtime_error {
 public:
  /// An error at a line (1-based) of a text file.
  static InputError at_line(std::string_view file, std::size_t line, std::string_view message);
  /// An error at a line and column (both 1-based) of a text file.
  static InputError at_column(std::string_view file, std::size_t line, std::size_t column,
                              std::string_view message);
  /// An error at a JSON path such as `primitives[3].hi`.
  static InputError at_field(std::string_view file, std::string_view field, std::string_view message);
  /// An error that concerns the whole file (cannot open, cannot read).
  static InputError at_file(std::string_view file, std::string_view message);

  /// The message without the place prefix.
  const std::string& message() const { return message_; }

 private:
  InputError(const std::string& full, std::string_view message);
  std::string message_;
};

/// `text` made safe for a one-line message: control bytes escaped, at most `max_len` bytes kept
/// (an ellipsis marks a cut).
std::string printable(std::string_view text, std::size_t max_len = 40);

}  // namespace isect::io
