#include "output_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <sens/error.hpp>
#include <set>
#include <system_error>

namespace sens::cli {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& message) { throw Error(ErrorKind::invalid_input, message); }

std::string reason(int err) { return std::strerror(err); }

// "--json: " or "" for messages without a flag.
std::string prefix(const std::string& flag) { return flag.empty() ? std::string() : flag + ": "; }

fs::path folder_of(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

// The folder must exist, be a folder, and be writable and searchable (for the temporary file and
// the rename).
void check_writable_folder(const std::string& flag, const std::string& path, const fs::path& folder) {
  struct stat st {};
  if (stat(folder.c_str(), &st) != 0) {
    const int err = errno;
    fail(fmt::format("{}cannot write '{}': folder '{}': {}", prefix(flag), path, folder.string(), reason(err)));
  }
  if (!S_ISDIR(st.st_mode))
    fail(fmt::format("{}cannot write '{}': '{}' is not a folder", prefix(flag), path, folder.string()));
  if (access(folder.c_str(), W_OK | X_OK) != 0) {
    const int err = errno;
    fail(fmt::format("{}cannot write '{}': folder '{}': {}", prefix(flag), path, folder.string(), reason(err)));
  }
}

std::string random_suffix() {
  static std::mt19937_64 rng{std::random_device{}() ^ (static_cast<std::uint64_t>(getpid()) << 32)};
  return fmt::format("{:016x}", rng());
}

void fsync_path(const fs::path& p, bool directory, const std::string& what) {
  const int fd = open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | (directory ? O_DIRECTORY : 0));
  if (fd < 0) {
    const int err = errno;
    fail(fmt::format("cannot flush {}: {}", what, reason(err)));
  }
  // Some file systems do not flush folders (EINVAL); there is nothing more to do there.
  if (fsync(fd) != 0 && !(directory && errno == EINVAL)) {
    const int err = errno;
    close(fd);
    fail(fmt::format("cannot flush {}: {}", what, reason(err)));
  }
  if (close(fd) != 0) {
    const int err = errno;
    fail(fmt::format("cannot flush {}: {}", what, reason(err)));
  }
}

// Blocks the signals that would end the process while a commit runs.
class SignalBlock {
 public:
  SignalBlock() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, &m_old);
  }
  ~SignalBlock() { pthread_sigmask(SIG_SETMASK, &m_old, nullptr); }
  SignalBlock(const SignalBlock&) = delete;
  SignalBlock& operator=(const SignalBlock&) = delete;

 private:
  sigset_t m_old{};
};

}  // namespace

void write_all(int fd, std::string_view data, const std::string& what) {
  while (!data.empty()) {
    const ssize_t r = write(fd, data.data(), data.size());
    if (r < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      fail(fmt::format("cannot write {}: {}", what, reason(err)));
    }
    if (r == 0) fail(fmt::format("cannot write {}: the write wrote nothing", what));
    data.remove_prefix(static_cast<std::size_t>(r));
  }
}

void write_new_file(const fs::path& path, std::string_view data) {
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    fail(fmt::format("cannot create '{}': {}", path.string(), reason(err)));
  }
  try {
    write_all(fd, data, fmt::format("'{}'", path.string()));
  } catch (...) {
    close(fd);
    throw;
  }
  if (close(fd) != 0) {
    const int err = errno;
    fail(fmt::format("cannot write '{}': {}", path.string(), reason(err)));
  }
}

struct OutputSet::Target {
  enum class Kind { standard_output, in_place, replace, folder };
  Kind kind = Kind::replace;
  std::string flag;
  std::string path;  // as given
  fs::path folder;   // replace: the folder of the file
  std::string text;
  bool has_text = false;
  fs::path temp;  // replace: the temporary file, while it exists
  // folder:
  std::vector<std::string> names;
  bool created = false;
  fs::path staging;
  std::vector<std::string> adopted;
};

OutputSet::OutputSet(std::vector<fs::path> inputs) : m_inputs(std::move(inputs)) {}

OutputSet::~OutputSet() {
  if (!m_committed) cleanup();
}

void OutputSet::cleanup() noexcept {
  for (auto& t : m_targets) {
    std::error_code ec;
    if (!t.temp.empty()) {
      unlink(t.temp.c_str());
      t.temp.clear();
    }
    if (!t.staging.empty()) {
      fs::remove_all(t.staging, ec);
      t.staging.clear();
    }
    if (t.created) {
      rmdir(t.path.c_str());  // only if it is still empty
      t.created = false;
    }
  }
}

OutputSet::Handle OutputSet::declare_file(const std::string& flag, const std::string& path) {
  Target t;
  t.flag = flag;
  t.path = path;
  if (path == "-") {
    t.kind = Target::Kind::standard_output;
    m_targets.push_back(std::move(t));
    return m_targets.size() - 1;
  }
  if (path.empty()) fail(fmt::format("{}an empty path was given", prefix(flag)));
  struct stat st {};
  if (lstat(path.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode)) {
      fail(fmt::format("{}'{}' is a symbolic link; sens does not write through links (name the file it points to)",
                       prefix(flag), path));
    }
    if (S_ISDIR(st.st_mode)) fail(fmt::format("{}'{}' is a directory, not a file", prefix(flag), path));
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
      if (access(path.c_str(), W_OK) != 0) {
        const int err = errno;
        fail(fmt::format("{}cannot write '{}': {}", prefix(flag), path, reason(err)));
      }
      t.kind = Target::Kind::in_place;
    } else if (!S_ISREG(st.st_mode)) {
      fail(fmt::format("{}'{}' is neither a regular file nor a character device or FIFO; refusing to write it",
                       prefix(flag), path));
    }
    for (const auto& in : m_inputs) {
      struct stat is {};
      if (stat(in.c_str(), &is) == 0 && is.st_dev == st.st_dev && is.st_ino == st.st_ino) {
        fail(fmt::format("{}'{}' is an input of this command ('{}'); refusing to overwrite it", prefix(flag), path,
                         in.string()));
      }
    }
  } else if (errno != ENOENT) {
    const int err = errno;
    fail(fmt::format("{}cannot write '{}': {}", prefix(flag), path, reason(err)));
  }
  if (t.kind == Target::Kind::replace) {
    t.folder = folder_of(path);
    check_writable_folder(flag, path, t.folder);
  }
  // The same file twice (--json x.json --plots . with x.json == nodes.dat, or a path spelled two
  // ways) would race with itself.
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(fs::absolute(path, ec), ec);
  for (const auto& other : m_targets) {
    if (other.kind == Target::Kind::standard_output || other.kind == Target::Kind::folder) continue;
    std::error_code oec;
    if (fs::weakly_canonical(fs::absolute(other.path, oec), oec) == canonical && !ec && !oec) {
      fail(fmt::format("{}'{}' is also the output of {}", prefix(flag), path, other.flag));
    }
  }
  m_targets.push_back(std::move(t));
  return m_targets.size() - 1;
}

OutputSet::Handle OutputSet::declare_folder(const std::string& flag, const std::string& dir,
                                            const std::vector<std::string>& names) {
  if (dir.empty()) fail(fmt::format("{}an empty folder name was given", prefix(flag)));
  Target t;
  t.kind = Target::Kind::folder;
  t.flag = flag;
  t.path = dir;
  t.names = names;
  struct stat st {};
  if (stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) fail(fmt::format("{}'{}' exists and is not a folder", prefix(flag), dir));
    for (const auto& name : names) (void)declare_file(flag, (fs::path(dir) / name).string());
    // Those files are written by rename from the staging folder, not as file targets.
    m_targets.resize(m_targets.size() - names.size());
    check_writable_folder(flag, dir, dir);
  } else if (errno == ENOENT) {
    check_writable_folder(flag, dir, folder_of(fs::path(dir).lexically_normal()));
  } else {
    const int err = errno;
    fail(fmt::format("{}cannot use folder '{}': {}", prefix(flag), dir, reason(err)));
  }
  m_targets.push_back(std::move(t));
  return m_targets.size() - 1;
}

void OutputSet::set_text(Handle file, std::string text) {
  Target& t = m_targets.at(file);
  t.text = std::move(text);
  t.has_text = true;
}

void OutputSet::append_stdout(std::string_view text) { m_stdout += text; }

fs::path OutputSet::staging_folder(Handle folder) {
  Target& t = m_targets.at(folder);
  if (!t.staging.empty()) return t.staging;
  if (mkdir(t.path.c_str(), 0777) == 0) {
    t.created = true;
  } else if (errno != EEXIST) {
    const int err = errno;
    fail(fmt::format("{}cannot create folder '{}': {}", prefix(t.flag), t.path, reason(err)));
  }
  std::string pattern = (fs::path(t.path) / ".sens-staging-XXXXXX").string();
  if (!mkdtemp(pattern.data())) {
    const int err = errno;
    fail(fmt::format("{}cannot create a folder in '{}': {}", prefix(t.flag), t.path, reason(err)));
  }
  t.staging = pattern;
  return t.staging;
}

void OutputSet::adopt(Handle folder, const std::string& name) { m_targets.at(folder).adopted.push_back(name); }

void OutputSet::commit() {
  const SignalBlock block;
  try {
    // 1. Every regular file complete and on disk under a temporary name.
    for (auto& t : m_targets) {
      if (t.kind == Target::Kind::replace && t.has_text) {
        const fs::path target(t.path);
        std::string base = target.filename().string().substr(0, 200);
        for (int attempt = 0; t.temp.empty(); ++attempt) {
          const fs::path temp = t.folder / fmt::format(".{}.sens-{}", base, random_suffix());
          const int fd = open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
          if (fd < 0) {
            const int err = errno;
            if (err == EEXIST && attempt < 100) continue;
            fail(fmt::format("{}cannot write '{}': cannot create a temporary file in '{}': {}", prefix(t.flag), t.path,
                             t.folder.string(), reason(err)));
          }
          t.temp = temp;
          try {
            write_all(fd, t.text, fmt::format("'{}'", t.path));
          } catch (...) {
            close(fd);
            throw;
          }
          if (fsync(fd) != 0) {
            const int err = errno;
            close(fd);
            fail(fmt::format("{}cannot write '{}': {}", prefix(t.flag), t.path, reason(err)));
          }
          if (close(fd) != 0) {
            const int err = errno;
            fail(fmt::format("{}cannot write '{}': {}", prefix(t.flag), t.path, reason(err)));
          }
        }
      } else if (t.kind == Target::Kind::folder) {
        for (const auto& name : t.adopted)
          fsync_path(t.staging / name, false, fmt::format("'{}'", (fs::path(t.path) / name).string()));
      }
    }
    // 2. Targets written in place (devices, FIFOs) and standard output.
    for (auto& t : m_targets) {
      if (t.kind != Target::Kind::in_place || !t.has_text) continue;
      const int fd = open(t.path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
      if (fd < 0) {
        const int err = errno;
        fail(fmt::format("{}cannot write '{}': {}", prefix(t.flag), t.path, reason(err)));
      }
      try {
        write_all(fd, t.text, fmt::format("'{}'", t.path));
      } catch (const Error& e) {
        close(fd);
        fail(prefix(t.flag) + e.what());
      }
      if (close(fd) != 0) {
        const int err = errno;
        fail(fmt::format("{}cannot write '{}': {}", prefix(t.flag), t.path, reason(err)));
      }
    }
    std::string out;
    for (const auto& t : m_targets)
      if (t.kind == Target::Kind::standard_output && t.has_text) out += t.text;
    out += m_stdout;
    write_all(STDOUT_FILENO, out, "to standard output");
    // 3. The renames, then the folders flushed so that the new names are on disk too.
    std::set<fs::path> folders;
    for (auto& t : m_targets) {
      if (t.kind == Target::Kind::replace && !t.temp.empty()) {
        if (rename(t.temp.c_str(), t.path.c_str()) != 0) {
          const int err = errno;
          fail(fmt::format("{}cannot replace '{}': {}", prefix(t.flag), t.path, reason(err)));
        }
        t.temp.clear();
        folders.insert(t.folder);
      } else if (t.kind == Target::Kind::folder && !t.staging.empty()) {
        for (const auto& name : t.adopted) {
          const fs::path to = fs::path(t.path) / name;
          if (rename((t.staging / name).c_str(), to.c_str()) != 0) {
            const int err = errno;
            fail(fmt::format("{}cannot replace '{}': {}", prefix(t.flag), to.string(), reason(err)));
          }
        }
        std::error_code ec;
        fs::remove_all(t.staging, ec);
        t.staging.clear();
        t.created = false;
        folders.insert(fs::path(t.path));
        folders.insert(folder_of(fs::path(t.path).lexically_normal()));
      }
    }
    for (const auto& f : folders) fsync_path(f, true, fmt::format("folder '{}'", f.string()));
  } catch (...) {
    cleanup();
    throw;
  }
  m_committed = true;
}

}  // namespace sens::cli
