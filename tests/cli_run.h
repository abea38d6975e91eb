// tests/cli_run.h — running the built `isect` (ISECT_CLI_PATH) from a test: a temporary directory,
// the command's exit code, stdout and stderr, with the command line kept for failure messages.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace isect::testing {

struct CliRun {
  int code = -1;
  std::string out, err, command;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

inline std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::size_t line_count(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

/// A fixture with a temporary directory and run(): `env` is prepended to the command ("A=b").
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/isect_cli_test_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  CliRun run(const std::vector<std::string>& args, const std::string& env = "") const {
    std::string cmd = quoted(ISECT_CLI_PATH);
    for (const std::string& a : args) {
      cmd += ' ';
      cmd += quoted(a);
    }
    CliRun r;
    r.command = (env.empty() ? "" : env + " ") + cmd;
    const std::string full = r.command + " > " + quoted((dir_ / "stdout").string()) + " 2> " +
                             quoted((dir_ / "stderr").string()) + " < /dev/null";
    const int status = std::system(full.c_str());
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "stdout");
    r.err = slurp(dir_ / "stderr");
    return r;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  std::filesystem::path dir_;
};

}  // namespace isect::testing
