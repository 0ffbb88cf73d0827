// What `sens` writes: a unique temporary file renamed into place, no link
// followed, no input overwritten, standard output checked, files and folders flushed, character
// devices and FIFOs written in place, the path checked before the work, and concurrent writers of
// one path that never mix (apps/sens/output_file.hpp).
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <sens/error.hpp>
#include <thread>

#include "cli_test_support.hpp"
#include "output_file.hpp"

namespace {

using namespace sens;
using namespace sens::test;

std::vector<std::string> quick_propagation(const std::string& json) {
  return propagate_two_body({"--state", leo_state, "--tof", "60", "--order", "0", "--json", json});
}

// The temporary name was `<target>.tmp-sens`, opened with truncation, following links: a
// link planted under that name sent the result into whatever it pointed to.
TEST(CliOutput, APlantedTemporaryNameIsNotFollowed) {
  TempDir dir;
  write_file(dir / "victim.txt", "precious\n");
  fs::create_symlink(dir / "victim.txt", dir / "out.json.tmp-sens");
  const CliRun r = run_cli(quick_propagation("out.json"), dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "victim.txt"), "precious\n");
  EXPECT_FALSE(fs::is_symlink(dir / "out.json"));
  EXPECT_TRUE(is_complete_result(read_file(dir / "out.json")));
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"out.json", "out.json.tmp-sens", "victim.txt"}));
}

// A target that is a symbolic link is refused, naming it; what it points to is untouched.
TEST(CliOutput, ASymbolicLinkTargetIsRefused) {
  TempDir dir;
  write_file(dir / "victim.txt", "precious\n");
  fs::create_symlink(dir / "victim.txt", dir / "out.json");
  const CliRun r = run_cli(quick_propagation("out.json"), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "sens: error: --json: 'out.json' is a symbolic link; sens does not write through links (name the file it "
            "points to)\n");
  EXPECT_EQ(read_file(dir / "victim.txt"), "precious\n");
  EXPECT_TRUE(fs::is_symlink(dir / "out.json"));
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"out.json", "victim.txt"}));
}

// A failed rename was reported as "cannot move the output into 'x': Success" (the errno
// was overwritten by the clean-up). A directory target is now refused before the work, by name.
TEST(CliOutput, ADirectoryTargetIsRefusedNamingIt) {
  TempDir dir;
  fs::create_directory(dir / "out.json");
  write_file(dir / "out.json" / "keep.txt", "x");
  const CliRun r = run_cli(quick_propagation("out.json"), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "sens: error: --json: 'out.json' is a directory, not a file\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.json"});
  EXPECT_EQ(read_file(dir / "out.json" / "keep.txt"), "x");
}

// A rename that fails names the path and the system's reason, and leaves no
// temporary file behind.
TEST(CliOutput, AFailedRenameKeepsTheSystemsReason) {
  TempDir dir;
  const std::string target = (dir / "out.json").string();
  cli::OutputSet out;
  const auto h = out.declare_file("--json", target);
  fs::create_directory(target);  // the target turns into a non-empty folder after the check
  write_file(dir / "out.json" / "keep.txt", "x");
  out.set_text(h, "{}\n");
  expect_error([&] { out.commit(); }, ErrorKind::invalid_input,
               fmt::format("--json: cannot replace '{}': Is a directory", target));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.json"});
}

// Writes to standard output were not checked: `sens list --json > /dev/full` exited 0.
TEST(CliOutput, StandardOutputWritesAreChecked) {
  TempDir dir;
  const CliOptions full{{}, "/dev/full"};
  const std::string message = "sens: error: cannot write to standard output: No space left on device\n";
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"list", "--json"},
           {"list"},
           quick_propagation("-"),
           propagate_two_body({"--state", leo_state, "--tof", "60"}),
           {"validate", "--model", "two_body", "--backends", "variational,dual", "--state", leo_state, "--tof", "60"},
       }) {
    const CliRun r = run_cli(args, dir.path(), full);
    EXPECT_EQ(r.exit_code, 1) << args[0];
    EXPECT_EQ(r.err, message) << args[0];
  }
  EXPECT_TRUE(dir.entries().empty());
}

// Neither the file nor its folder was flushed, so a crash after `sens` returned could
// lose the result. Seen with strace: one fsync for the file, one for the folder.
TEST(CliOutput, TheFileAndItsFolderAreFlushed) {
  TempDir dir;
  if (std::system("strace -V >/dev/null 2>&1") != 0) GTEST_SKIP() << "strace is not installed";
  // Appends only (GCC 12 warns, falsely, on `"literal" + std::string&&`).
  std::string cmd = "cd ";
  cmd += shell_quote(dir.path().string());
  cmd += " && SENS_PLUGIN_PATH= strace -f -qq -e trace=fsync -o ";
  cmd += shell_quote((dir / "trace").string());
  cmd += ' ';
  cmd += shell_quote(SENS_TEST_CLI);
  for (const auto& a : quick_propagation("out.json")) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  cmd += " >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0 && !fs::exists(dir / "out.json")) GTEST_SKIP() << "strace cannot trace here";
  const std::string trace = read_file(dir / "trace");
  std::size_t fsyncs = 0;
  for (const auto& line : lines_of(trace))
    if (line.find("fsync(") != std::string::npos && line.find("= 0") != std::string::npos) ++fsyncs;
  EXPECT_GE(fsyncs, 2u) << trace;
  EXPECT_TRUE(is_complete_result(read_file(dir / "out.json")));
}

// An output could overwrite an input: `--model ./sens-model-two_body.so --json` the same
// file replaced the plugin. The same file by another name (a hard link) is caught too.
TEST(CliOutput, AnInputIsNeverOverwritten) {
  TempDir dir;
  const fs::path plugin = dir / "sens-model-two_body.so";
  fs::copy_file(model_plugin("two_body"), plugin);
  fs::create_hard_link(plugin, dir / "link.json");
  const std::string before = read_file(plugin);
  for (const std::string& target : {plugin.string(), std::string("link.json")}) {
    const CliRun r = run_cli({"propagate", "--model", plugin.string(), "--backend", "variational", "--state", leo_state,
                              "--tof", "60", "--json", target},
                             dir.path());
    EXPECT_EQ(r.exit_code, 1) << target;
    EXPECT_EQ(r.err, fmt::format("sens: error: --json: '{}' is an input of this command ('{}'); refusing to "
                                 "overwrite it\n",
                                 target, plugin.string()));
  }
  EXPECT_EQ(read_file(plugin), before);
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"link.json", "sens-model-two_body.so"}));
}

// An unwritable output path was found only after the work (here the work fails too: the
// output's error must come first, before the propagation that would fail).
TEST(CliOutput, ThePathIsCheckedBeforeTheWork) {
  TempDir dir;
  const CliRun r =
      run_cli(propagate_two_body({"--state", "7000,0,0,0,0,0", "--tof", "3000", "--json", "/nonexistent/out.json"}),
              dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "sens: error: --json: cannot write '/nonexistent/out.json': folder '/nonexistent': No such file or "
            "directory\n");
  // A propagation of about a minute is not started at all.
  const auto start = std::chrono::steady_clock::now();
  const CliRun slow =
      run_cli(propagate_two_body({"--state", leo_state, "--tof", "1e8", "--json", "nowhere/out.json"}), dir.path());
  EXPECT_EQ(slow.exit_code, 1);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_NE(slow.err.find("cannot write 'nowhere/out.json': folder 'nowhere': No such file or directory"),
            std::string::npos)
      << slow.err;
  const CliRun val = run_cli({"validate", "--model", "two_body", "--backends", "variational", "--state", leo_state,
                              "--tof", "1e8", "--json", "nowhere/out.json"},
                             dir.path());
  EXPECT_EQ(val.exit_code, 1);
  EXPECT_NE(val.err.find("folder 'nowhere'"), std::string::npos) << val.err;
  EXPECT_TRUE(dir.entries().empty());
}

// Character devices are written in place (docs/reference/output-files.md): /dev/null takes the result, /dev/full
// says why it cannot.
TEST(CliOutput, CharacterDevicesAreWrittenInPlace) {
  TempDir dir;
  const CliRun null = run_cli(quick_propagation("/dev/null"), dir.path());
  EXPECT_EQ(null.exit_code, 0) << null.err;
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  const CliRun full = run_cli(quick_propagation("/dev/full"), dir.path());
  EXPECT_EQ(full.exit_code, 1);
  EXPECT_EQ(full.out, "");  // nothing is printed when the output failed
  EXPECT_EQ(full.err, "sens: error: --json: cannot write '/dev/full': No space left on device\n");
  EXPECT_TRUE(dir.entries().empty());
}

// A FIFO is written in place, not replaced by a regular file.
TEST(CliOutput, AFifoIsWrittenInPlace) {
  TempDir dir;
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] {
    const int fd = open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
    if (fd < 0) return;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    bool opened = false;  // a writer appeared (before that, read() returns 0 too)
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char buf[4096];
      const ssize_t n = read(fd, buf, sizeof buf);
      if (n > 0) {
        received.append(buf, static_cast<std::size_t>(n));
        opened = true;
      } else if (n == 0 && opened) {
        break;
      } else if (n == 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    close(fd);
  });
  const CliRun r = run_cli(quick_propagation("pipe"), dir.path());
  reader.join();
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_TRUE(is_complete_result(received)) << received;
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"pipe"});
}

// A new file gets the mode 0666 less the umask, as any file a program creates.
TEST(CliOutput, ANewFileTakesTheUmask) {
  TempDir dir;
  const mode_t old = umask(027);
  const CliRun r = run_cli(quick_propagation("out.json"), dir.path());
  umask(old);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(stat((dir / "out.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
}

// The concurrency test: `processes` runs of `sens propagate --json out.json` at once,
// `rounds` times. After every round the file is one complete result, every exit status is 0 and
// no temporary file is left. (With the fixed temporary name, writers truncated each other's file
// and renamed it away from under each other: partial files and "No such file" failures.)
void concurrent_writers(int processes, int rounds) {
  TempDir dir;
  const auto args = quick_propagation("out.json");
  for (int round = 0; round < rounds; ++round) {
    std::vector<pid_t> pids;
    for (int k = 0; k < processes; ++k) {
      pids.push_back(spawn_cli(args, dir.path(), dir / fmt::format("out{}.txt", k), dir / fmt::format("err{}.txt", k)));
      ASSERT_GT(pids.back(), 0);
    }
    for (int k = 0; k < processes; ++k) {
      const int status = wait_exit_status(pids[static_cast<std::size_t>(k)]);
      ASSERT_EQ(status, 0) << "round " << round << ", process " << k << ": "
                           << read_file(dir / fmt::format("err{}.txt", k));
    }
    const std::string text = read_file(dir / "out.json");
    ASSERT_TRUE(is_complete_result(text)) << "round " << round << ":\n" << text;
    for (const auto& e : dir.entries())
      ASSERT_TRUE(e == "out.json" || e.rfind("out", 0) == 0 || e.rfind("err", 0) == 0) << "left behind: " << e;
  }
}

int rounds_from_env(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

TEST(CliOutput, TwoConcurrentWritersOfOnePath) { concurrent_writers(2, 300); }

// 8 x 40 rounds here; the slow test CliOutputSlow.EightConcurrentWriters300Rounds (ctest -L slow)
// runs this with SENS_TEST_CONCURRENT_ROUNDS=300.
TEST(CliOutput, EightConcurrentWritersOfOnePath) {
  concurrent_writers(8, rounds_from_env("SENS_TEST_CONCURRENT_ROUNDS", 40));
}

}  // namespace
