// Helpers shared by the engine tests: temporary folders, environment overrides, running the
// `sens` executable, and checking a sens::Error's kind and exact message.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iterator>
#include <optional>
#include <sens/error.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sens_test/temp_dir.hpp"

namespace sens::test {

namespace fs = std::filesystem;

inline const fs::path plugin_dir{SENS_TEST_PLUGIN_DIR};
inline const fs::path bad_plugin_dir{SENS_TEST_BAD_PLUGIN_DIR};

inline fs::path model_plugin(const std::string& name) { return plugin_dir / ("sens-model-" + name + ".so"); }
inline fs::path backend_plugin(const std::string& name) { return plugin_dir / ("sens-backend-" + name + ".so"); }
inline fs::path bad_plugin(const std::string& name) { return bad_plugin_dir / ("sens-model-" + name + ".so"); }

using sens_test::TempDir;  // sens_test/temp_dir.hpp

// Sets (or, with std::nullopt, unsets) an environment variable for the scope.
class ScopedEnv {
 public:
  ScopedEnv(std::string name, const std::optional<std::string>& value) : m_name(std::move(name)) {
    if (const char* old = std::getenv(m_name.c_str())) m_old = old;
    if (value) {
      setenv(m_name.c_str(), value->c_str(), 1);
    } else {
      unsetenv(m_name.c_str());
    }
  }
  ~ScopedEnv() {
    if (m_old) {
      setenv(m_name.c_str(), m_old->c_str(), 1);
    } else {
      unsetenv(m_name.c_str());
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string m_name;
  std::optional<std::string> m_old;
};

inline std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Single-quotes a word for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  out += '\'';
  return out;
}

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

// Runs the built `sens` with `args`, in `cwd`, with SENS_PLUGIN_PATH empty (the build tree's
// plugins only), capturing both streams.
inline CliRun run_cli(const std::vector<std::string>& args, const fs::path& cwd) {
  const fs::path out = cwd / ".stdout", err = cwd / ".stderr";
  // Built by appends only (GCC 12 warns, falsely, on `"literal" + std::string&&`).
  std::string cmd = "cd ";
  cmd += shell_quote(cwd.string());
  cmd += " && SENS_PLUGIN_PATH= ";
  cmd += shell_quote(SENS_TEST_CLI);
  for (const auto& a : args) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  cmd += " >";
  cmd += shell_quote(out.string());
  cmd += " 2>";
  cmd += shell_quote(err.string());
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

// Runs `f`, expecting a sens::Error of `kind` whose message is exactly `message`.
inline void expect_error(const std::function<void()>& f, ErrorKind kind, const std::string& message) {
  try {
    f();
    ADD_FAILURE() << "expected sens::Error(" << to_string(kind) << ", \"" << message << "\"), but nothing was thrown";
  } catch (const Error& e) {
    EXPECT_EQ(to_string(e.kind()), std::string(to_string(kind))) << e.what();
    EXPECT_EQ(std::string(e.what()), message);
  }
}

// Runs `f`, expecting a sens::Error of `kind`; returns its message for further checks.
inline std::string error_message(const std::function<void()>& f, ErrorKind kind) {
  try {
    f();
    ADD_FAILURE() << "expected sens::Error(" << to_string(kind) << "), but nothing was thrown";
  } catch (const Error& e) {
    EXPECT_EQ(to_string(e.kind()), std::string(to_string(kind))) << e.what();
    return e.what();
  }
  return {};
}

}  // namespace sens::test
