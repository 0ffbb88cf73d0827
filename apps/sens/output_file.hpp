// sens CLI: writing what a command produces, so that nothing is lost, mixed or left half-written.
//
// Every output of a command (--json, --plots, the text on standard output) is declared before the
// work starts, which checks the path, and written only once all of it has been produced:
//
//   OutputSet out(inputs);                               // the command's input files
//   const auto json = out.declare_file("--json", path);  // refused now, before any work
//   ... the work ...
//   out.set_text(json, text);
//   out.set_stdout(summary);
//   out.commit();                                        // all of it, or an Error and nothing
//
// A file target is one of
//   "-"                      standard output;
//   a character device or a FIFO (/dev/null, /dev/stdout, a named pipe): written in place, since
//                            it cannot be replaced by a rename (/dev/full fails with "No space
//                            left on device");
//   a missing or regular file: written to a new temporary file in the same folder (a unique name,
//                            O_CREAT|O_EXCL|O_NOFOLLOW|O_CLOEXEC, mode 0666 & ~umask), flushed
//                            (fsync of the file) and renamed over the target, then the folder is
//                            flushed: a reader sees the old file or the whole new one, and
//                            concurrent writers never mix their bytes; the last rename wins.
// Refused, naming the path: a symbolic link, a directory, a socket or block device, a file in a
// folder that does not exist or cannot be written, a file that is one of the command's inputs
// (the same device and inode), and a path declared twice. Every message names the path and the
// system's reason (strerror).
//
// commit() writes the temporary files first, then the in-place targets and standard output, then
// renames; a failure before the renames leaves nothing behind. It blocks SIGINT, SIGTERM and
// SIGHUP while it runs (a signal is delivered after it). Whatever was not committed is removed
// when the OutputSet is destroyed: temporary files, staging folders, and a --plots folder it
// created.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sens::cli {

// Writes all of `data` to the file descriptor, retrying partial writes and EINTR; throws
// Error(invalid_input) "cannot write <what>: <strerror>".
void write_all(int fd, std::string_view data, const std::string& what);

// Creates `path` (which must not exist, O_EXCL|O_NOFOLLOW) holding `data`, every write and the
// close checked.
void write_new_file(const std::filesystem::path& path, std::string_view data);

class OutputSet {
 public:
  // `inputs`: files the command reads (plugins, a warm-start file); no output may be one of them.
  explicit OutputSet(std::vector<std::filesystem::path> inputs = {});
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  using Handle = std::size_t;

  // Checks `path` as a target for `flag` (see above) and remembers it; "-" is standard output.
  Handle declare_file(const std::string& flag, const std::string& path);
  // A folder for several files (--plots DIR): it must be a folder, or be creatable (its parent
  // exists and is writable); each of `names` inside it is checked as a file target.
  Handle declare_folder(const std::string& flag, const std::string& dir, const std::vector<std::string>& names);

  // The text of a declared file.
  void set_text(Handle file, std::string text);
  // Text for standard output, written at commit after the in-place targets.
  void append_stdout(std::string_view text);

  // A private, empty folder inside the declared folder (creating that first if needed) where the
  // files are produced; adopt() then marks one of them for the commit.
  [[nodiscard]] std::filesystem::path staging_folder(Handle folder);
  void adopt(Handle folder, const std::string& name);

  void commit();

 private:
  struct Target;
  std::vector<std::filesystem::path> m_inputs;
  std::vector<Target> m_targets;
  std::string m_stdout;
  bool m_committed = false;
  void cleanup() noexcept;
};

}  // namespace sens::cli
