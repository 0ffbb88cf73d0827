// Helpers shared by the engine tests: temporary folders, environment overrides, running the
// `sens` executable, and checking a sens::Error's kind and exact message.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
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

// How run_cli runs `sens`: extra environment assignments ("NAME=value", after SENS_PLUGIN_PATH=),
// and where standard output goes (empty: captured into CliRun::out).
struct CliOptions {
  std::vector<std::string> env;
  std::string stdout_path;
};

// Runs the built `sens` with `args`, in `cwd`, with SENS_PLUGIN_PATH empty (the build tree's
// plugins only) unless options.env sets it, capturing both streams.
inline CliRun run_cli(const std::vector<std::string>& args, const fs::path& cwd, const CliOptions& options) {
  const fs::path out = cwd / ".stdout", err = cwd / ".stderr";
  // Built by appends only (GCC 12 warns, falsely, on `"literal" + std::string&&`).
  std::string cmd = "cd ";
  cmd += shell_quote(cwd.string());
  cmd += " && SENS_PLUGIN_PATH= ";
  for (const auto& e : options.env) {
    const auto eq = e.find('=');
    cmd += e.substr(0, eq + 1);
    cmd += shell_quote(e.substr(eq + 1));
    cmd += ' ';
  }
  cmd += shell_quote(SENS_TEST_CLI);
  for (const auto& a : args) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  cmd += " >";
  cmd += shell_quote(options.stdout_path.empty() ? out.string() : options.stdout_path);
  cmd += " 2>";
  cmd += shell_quote(err.string());
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (options.stdout_path.empty()) r.out = read_file(out);
  r.err = read_file(err);
  std::error_code ec;
  fs::remove(out, ec);
  fs::remove(err, ec);
  return r;
}

inline CliRun run_cli(const std::vector<std::string>& args, const fs::path& cwd) { return run_cli(args, cwd, {}); }

// Starts the built `sens` with `args` in `cwd` without waiting: standard output and error go to
// the files `out` and `err`, the environment is this process's with SENS_PLUGIN_PATH empty.
// Returns the process id (wait_exit_status waits for it), or -1.
inline pid_t spawn_cli(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& out,
                       const fs::path& err) {
  std::vector<std::string> env = {"SENS_PLUGIN_PATH="};
  for (char** e = environ; *e; ++e)
    if (std::string(*e).rfind("SENS_PLUGIN_PATH=", 0) != 0) env.emplace_back(*e);
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_s = {SENS_TEST_CLI};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, SENS_TEST_CLI, &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// The exit status of a child, 128 + the signal when a signal ended it, -1 when waiting failed.
inline int wait_exit_status(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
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
