#include "gnuplot.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sens/error.hpp>

#include "run_control.hpp"

extern char** environ;

namespace sens::cli {

namespace fs = std::filesystem;

namespace {

// The first non-blank line of gnuplot's messages, for the error.
std::string first_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t") != std::string::npos) return line;
  return "no message";
}

// posix_spawn's file actions, destroyed at the end of the scope.
class SpawnActions {
 public:
  SpawnActions() : m_init_error(posix_spawn_file_actions_init(&m_actions)) {}
  ~SpawnActions() {
    if (m_init_error == 0) posix_spawn_file_actions_destroy(&m_actions);
  }
  SpawnActions(const SpawnActions&) = delete;
  SpawnActions& operator=(const SpawnActions&) = delete;
  // The error number of posix_spawn_file_actions_init, 0 when it succeeded.
  [[nodiscard]] int init_error() const { return m_init_error; }
  posix_spawn_file_actions_t* get() { return &m_actions; }

 private:
  posix_spawn_file_actions_t m_actions{};
  int m_init_error;
};

}  // namespace

std::string find_gnuplot(std::string_view option) {
  const char* env = std::getenv("PATH");
  const std::string path = env ? env : "/usr/local/bin:/usr/bin:/bin";
  for (std::size_t s = 0;;) {
    const auto colon = path.find(':', s);
    const std::string dir = path.substr(s, colon == std::string::npos ? std::string::npos : colon - s);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "gnuplot";
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && access(candidate.c_str(), X_OK) == 0) return candidate.string();
    if (colon == std::string::npos) break;
    s = colon + 1;
  }
  throw Error(ErrorKind::unsupported,
              fmt::format("{} needs gnuplot, which is not on PATH (Debian: apt-get install gnuplot)", option));
}

std::string gnuplot_quoted(std::string_view s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

void run_gnuplot(const std::string& gnuplot, const fs::path& dir, const std::string& script, std::string_view option) {
  SpawnActions actions;
  // Every step's error number is checked: gnuplot runs only with all of its file actions in place.
  int err = actions.init_error();
  if (err == 0) err = posix_spawn_file_actions_addchdir_np(actions.get(), dir.c_str());
  if (err == 0) err = posix_spawn_file_actions_addopen(actions.get(), STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  if (err == 0)
    err = posix_spawn_file_actions_addopen(actions.get(), STDOUT_FILENO, "gnuplot.log", O_WRONLY | O_CREAT | O_EXCL,
                                           0666);
  if (err == 0) err = posix_spawn_file_actions_adddup2(actions.get(), STDOUT_FILENO, STDERR_FILENO);
  std::string arg0 = "gnuplot", arg1 = script;
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  if (err == 0) err = posix_spawn(&pid, gnuplot.c_str(), actions.get(), nullptr, argv, environ);
  if (err != 0)
    throw Error(ErrorKind::unsupported, fmt::format("{}: cannot run {}: {}", option, gnuplot, std::strerror(err)));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw Error(ErrorKind::unsupported, fmt::format("{}: waiting for gnuplot: {}", option, std::strerror(errno)));
  }
  check_interrupted("while gnuplot was drawing");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                              : fmt::format("killed by signal {}", WTERMSIG(status));
    throw Error(ErrorKind::unsupported,
                fmt::format("{}: gnuplot failed ({}): {}", option, how, first_line(dir / "gnuplot.log")));
  }
}

}  // namespace sens::cli
