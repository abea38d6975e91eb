// cli/src/output.h — all-or-nothing output and terminal-only progress.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace isect::cli {

/// Writes `content` to `path` through a temporary file in the same directory that is renamed into
/// place only once everything is written, so a failure never leaves a partial or clobbered file.
/// Without a path, writes to stdout. Throws std::runtime_error naming the file on failure.
void write_output(const std::optional<std::string_view>& path, const std::string& content);

/// Status lines on stderr, shown only when stderr is a terminal (pipelines and tests see nothing).
class Progress {
 public:
  Progress();
  ~Progress();
  void step(std::string_view message);
  /// Erases the status line (before anything is written to a terminal stdout).
  void clear();

 private:
  bool tty_;
  bool shown_ = false;
};

/// "1:05" or "1:02:03": a duration for progress lines.
std::string clock_text(double seconds);

}  // namespace isect::cli
