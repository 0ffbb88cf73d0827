// A run of `sens` as it goes: the progress line, --max-steps, Ctrl-C
// and SIGTERM through the Monitor, and results that cannot be trusted (non-finite, a time of flight
// lost in the resolution of t0).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "cli_test_support.hpp"

namespace {

using namespace sens;
using namespace sens::test;

// Propagations of the LEO of about 0.1 s and 2.4 s here (order 0, rtol 1e-14, the model's compiled
// state integration), and one of hours.
const std::string half_second_tof = "2e7";
const std::string two_seconds_tof = "6e8";
const std::string hours_tof = "1e12";

std::vector<std::string> long_run(const std::string& tof, std::vector<std::string> extra = {}) {
  auto a = propagate_two_body({"--state", leo_state, "--tof", tof, "--order", "0"});
  for (auto& e : extra) a.push_back(std::move(e));
  return a;
}

// The text after the last '\r' of `s` (what a terminal shows of a line rewritten with '\r').
std::string after_last_cr(const std::string& s) {
  const auto p = s.rfind('\r');
  return p == std::string::npos ? s : s.substr(p + 1);
}

TEST(CliRun, TheProgressFlagDrawsOneLineRewrittenAndClearsIt) {
  TempDir dir;
  const auto start = std::chrono::steady_clock::now();
  const CliRun r = run_cli(long_run(half_second_tof, {"--progress", "--json", "out.json"}), dir.path());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find('\n'), std::string::npos) << "one line, rewritten: " << r.err;
  ASSERT_EQ(r.err.rfind("\rsens: t = ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(" % of [0, 2e+07])  "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" steps"), std::string::npos) << r.err;
  // Cleared at the end: blanks, then '\r'.
  ASSERT_GE(r.err.size(), 2u);
  EXPECT_EQ(r.err.back(), '\r');
  const std::string last = r.err.substr(r.err.rfind('\r', r.err.size() - 2) + 1);
  EXPECT_EQ(last.find_first_not_of(" \r"), std::string::npos) << "not cleared: " << last;
  // At most about 10 updates a second.
  double updates = 0;
  for (auto p = r.err.find("\rsens: t = "); p != std::string::npos; p = r.err.find("\rsens: t = ", p + 1)) ++updates;
  EXPECT_LE(updates, 10.0 * seconds + 3.0) << r.err;
  EXPECT_TRUE(is_complete_result(read_file(dir / "out.json")));
}

TEST(CliRun, NoProgressWhenStandardErrorIsNotATerminal) {
  TempDir dir;
  const CliRun r = run_cli(long_run(half_second_tof), dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

// Runs `sens args` on a pseudo-terminal and returns what it wrote there.
std::string run_on_terminal(const std::vector<std::string>& args) {
  std::vector<std::string> argv_s = {SENS_TEST_CLI};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  if (pid == 0) {
    setenv("SENS_PLUGIN_PATH", "", 1);
    execv(SENS_TEST_CLI, argv.data());
    _exit(127);
  }
  if (pid < 0) return "forkpty failed";
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(master, buf, sizeof buf);
    if (n > 0) {
      out.append(buf, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;  // EIO once the child has closed the terminal
    }
  }
  close(master);
  wait_exit_status(pid);
  return out;
}

TEST(CliRun, OnATerminalRunsLongerThanASecondShowTheirProgress) {
  const std::string slow = run_on_terminal(long_run(two_seconds_tof, {"--json", "/dev/null"}));
  EXPECT_NE(slow.find("\rsens: t = "), std::string::npos) << slow;
  EXPECT_NE(slow.find("% of [0, 6e+08]"), std::string::npos) << slow;
  const std::string fast = run_on_terminal(long_run("1e5", {"--json", "/dev/null"}));
  EXPECT_EQ(fast.find("sens: t = "), std::string::npos) << fast;
}

TEST(CliRun, MaxStepsLimitsTheIntegration) {
  TempDir dir;
  const CliRun r = run_cli(long_run("1e6", {"--max-steps", "100", "--json", "out.json"}), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  long accepted = 0, rejected = 0;
  ASSERT_EQ(std::sscanf(r.err.c_str(), "sens: error: variational: too many steps (%ld accepted, %ld rejected) at t = ",
                        &accepted, &rejected),
            2)
      << r.err;
  EXPECT_EQ(accepted + rejected, 100) << r.err;
  EXPECT_TRUE(dir.entries().empty());
  const CliRun enough = run_cli(long_run("1e4", {"--max-steps", "100000"}), dir.path());
  EXPECT_EQ(enough.exit_code, 0) << enough.err;
}

// Ctrl-C or SIGTERM during a long propagation: the Monitor stops it, nothing is written, one line
// says where it stopped, the status is 128 + the signal.
void expect_clean_stop(int sig, const std::string& name) {
  TempDir dir;
  const pid_t pid = spawn_cli(long_run(hours_tof, {"--progress", "--json", "out.json"}), dir.path(), dir / "out.txt",
                              dir / "err.txt");
  ASSERT_GT(pid, 0);
  // Wait until it is integrating (its first progress report), so that the signal hits the run.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (read_file(dir / "err.txt").find("sens: t = ") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(kill(pid, sig), 0);
  const int status = wait_exit_status(pid);
  EXPECT_EQ(status, 128 + sig);
  const std::string err = read_file(dir / "err.txt");
  const auto lines = lines_of(err);
  ASSERT_EQ(lines.size(), 1u) << err;
  const std::string shown = after_last_cr(lines[0]);
  EXPECT_EQ(shown.rfind(fmt::format("sens: interrupted by {} at t = ", name), 0), 0u) << err;
  EXPECT_NE(shown.find("; nothing was written"), std::string::npos) << err;
  EXPECT_EQ(read_file(dir / "out.txt"), "");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"err.txt", "out.txt"}));  // no output, no temporary file
}

TEST(CliRun, SigintStopsARunCleanly) { expect_clean_stop(SIGINT, "SIGINT"); }
TEST(CliRun, SigtermStopsARunCleanly) { expect_clean_stop(SIGTERM, "SIGTERM"); }

// A result that overflows is an error naming what went non-finite (the engine's checks,
// seen through the CLI): the integrator's check for variational, the result's entry for parallel.
TEST(CliRun, ANonFiniteResultIsAnErrorNamingIt) {
  TempDir dir;
  const std::string elements = "a=1e200,e=0,i=0,raan=0,argp=0,nu=0";
  const CliRun v =
      run_cli(propagate_two_body({"--elements", elements, "--tof", "100", "--json", "out.json"}), dir.path());
  EXPECT_EQ(v.exit_code, 1);
  EXPECT_EQ(v.err,
            "sens: error: variational: the right-hand side or the sensitivities became non-finite (NaN or infinity) at "
            "t = 0 while integrating from 0 to 100\n");
  const CliRun p = run_cli({"propagate", "--model", "two_body", "--backend", "parallel", "--elements", elements,
                            "--tof", "100", "--json", "out.json"},
                           dir.path());
  EXPECT_EQ(p.exit_code, 1);
  EXPECT_EQ(
      p.err.rfind("sens: error: parallel: the propagation from t = 0 to tf = 100 gave a non-finite stm entry [", 0), 0u)
      << p.err;
  EXPECT_TRUE(dir.entries().empty());
}

// T0 + tof == t0 for a nonzero tof (1e20 + 100) silently propagated nothing.
TEST(CliRun, ATimeOfFlightBelowTheResolutionOfT0IsRefused) {
  TempDir dir;
  const CliRun r = run_cli(
      propagate_two_body({"--state", leo_state, "--t0", "1e20", "--tof", "100", "--json", "out.json"}), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "sens: error: --tof 100 is below the resolution of --t0 1e20: t0 + tof == t0 in double precision (the "
            "doubles near t0 are 16384 apart); shift the time origin or lengthen the time of flight\n");
  // A zero time of flight stays the identity, at any t0.
  const CliRun zero = run_cli(propagate_two_body({"--state", leo_state, "--t0", "1e20", "--tof", "0"}), dir.path());
  EXPECT_EQ(zero.exit_code, 0) << zero.err;
}

}  // namespace
