// Plots through the embedded renderer (scripts/render_report.py) run by the Python interpreter.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "isect/report/report.h"

namespace isect::report {

extern const std::string_view kRenderScript;

namespace {

/// Runs `python` with `args`, feeding `input` on stdin; stdout is discarded, stderr is captured.
/// Returns the exit status (127 when it cannot be started).
int run_python(const std::string& python, const std::vector<std::string>& args, std::string_view input, std::string& err) {
  int in[2], errp[2];
  if (::pipe(in) != 0 || ::pipe(errp) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(in[0], 0);
    ::dup2(errp[1], 2);
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) ::dup2(devnull, 1);
    ::close(in[1]);
    ::close(errp[0]);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(python.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp(python.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(errp[1]);
  // A child that exits early must not kill us with SIGPIPE.
  struct sigaction ignore {}, old {};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ignore, &old);
  std::size_t off = 0;
  while (off < input.size()) {
    const ssize_t n = ::write(in[1], input.data() + off, input.size() - off);
    if (n <= 0) break;
    off += static_cast<std::size_t>(n);
  }
  ::close(in[1]);
  ::sigaction(SIGPIPE, &old, nullptr);
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(errp[0], buf, sizeof buf);
    if (n <= 0) break;
    err.append(buf, static_cast<std::size_t>(n));
  }
  ::close(errp[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

constexpr const char* kProbe = "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot";

std::string probe_python(std::string& tried) {
  std::vector<std::string> candidates;
  const char* p = std::getenv("ISECT_PYTHON");
  if (p != nullptr && *p != '\0') candidates = {p};
  else candidates = {"python3", "/usr/bin/python3"};
  for (const std::string& c : candidates) {
    std::string err;
    tried += (tried.empty() ? "" : ", ") + c;
    if (run_python(c, {"-c", kProbe}, "", err) == 0) return c;
  }
  return "";
}

/// The interpreter to plot with: $ISECT_PYTHON when set, else the first of python3 (on PATH) and
/// /usr/bin/python3 (Debian's, which python3-matplotlib installs for) that imports matplotlib.
/// Empty when none does; `tried` then names what was tried.
std::string find_python(std::string& tried) {
  static std::string found, found_tried;  // probed once per process
  static bool probed = false;
  if (probed) {
    tried = found_tried;
    return found;
  }
  probed = true;
  found = probe_python(found_tried);
  tried = found_tried;
  return found;
}

/// The last non-empty line of a message.
std::string last_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  const auto p = s.rfind('\n');
  return p == std::string::npos ? s : s.substr(p + 1);
}

}  // namespace

std::string plotting_unavailable() {
  std::string tried;
  if (!find_python(tried).empty()) return "";
  return "plots need Python 3 with matplotlib, and no interpreter tried (" + tried +
         ") can import it (Debian: apt-get install python3-matplotlib; scripts/install-deps.sh installs it)";
}

void render_plots(const std::string& report_json, const std::string& plots_dir) {
  std::string tried, err;
  const std::string python = find_python(tried);
  if (python.empty()) throw std::runtime_error(plotting_unavailable());
  const int rc = run_python(python, {"-", report_json, plots_dir}, kRenderScript, err);
  if (rc != 0) throw std::runtime_error("plotting failed: " + last_line(err));
}

}  // namespace isect::report
