// Output helpers of the command-line tool.
#include "output.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace isect::cli {

namespace {

std::string errno_text() { return std::strerror(errno); }

}  // namespace

void write_output(const std::optional<std::string_view>& path, const std::string& content) {
  if (!path) {
    if (std::fwrite(content.data(), 1, content.size(), stdout) != content.size() || std::fflush(stdout) != 0)
      throw std::runtime_error("<stdout>: write failed: " + errno_text());
    return;
  }
  const std::filesystem::path target(*path);
  std::error_code ec;
  if (std::filesystem::is_directory(target, ec)) throw std::runtime_error(target.string() + ": is a directory");
  // Same directory as the target, so the rename cannot cross file systems.
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::string name = ".";
  name += target.filename().string();
  name += ".tmp-XXXXXX";
  std::string tmpl = (dir / name).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) throw std::runtime_error(target.string() + ": cannot create file: " + errno_text());
  const char* p = content.data();
  std::size_t left = content.size();
  bool ok = true;
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      ok = false;
      break;
    }
    p += w;
    left -= static_cast<std::size_t>(w);
  }
  const std::string why = ok ? std::string() : errno_text();
  // mkstemp makes the file 0600; an output file gets the usual permissions.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  if (::close(fd) != 0 && ok) ok = false;
  if (!ok || std::rename(tmpl.c_str(), target.c_str()) != 0) {
    const std::string reason = why.empty() ? errno_text() : why;
    std::remove(tmpl.c_str());
    throw std::runtime_error(target.string() + ": cannot write file: " + reason);
  }
}

Progress::Progress() : tty_(::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() { clear(); }

void Progress::clear() {
  if (tty_ && shown_) std::fputs("\r\033[K", stderr);
  shown_ = false;
}

void Progress::step(std::string_view message) {
  if (!tty_) return;
  std::fprintf(stderr, "\r\033[Kisect: %.*s", static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
  shown_ = true;
}

std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace isect::cli
