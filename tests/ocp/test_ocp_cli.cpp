// `sens ocp solve` through its CLI11 definition: JSON keys, warm start from that JSON, the exact
// messages of refused input (warm-start files, node counts beyond the memory,
// IPOPT values), and the outputs: checked before the solve, never an input,
// committed together, plots drawn without a shell.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sens/error.hpp>
#include <sens/ocp/problems.hpp>
#include <sens/ocp/solver.hpp>
#include <sens/plugin/registry.hpp>
#include <string>
#include <vector>

#include "ocp_command.hpp"
#include "output_file.hpp"
#include "sens_test/temp_dir.hpp"

namespace {

// Parses `args` (without the program name) and runs the command.
int run(const std::vector<std::string>& args) {
  CLI::App app{"test"};
  auto cmd = sens::cli::add_ocp_command(app);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  app.parse(reversed);
  EXPECT_TRUE(sens::cli::ocp_command_selected(*cmd));
  const sens::Registry registry({SENS_TEST_PLUGIN_DIR});
  return sens::cli::run_ocp_command(registry, *cmd);
}

std::string error_of(const std::vector<std::string>& args) {
  try {
    run(args);
  } catch (const sens::Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> entries(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Standard output (the file descriptor, so that C stdio and IPOPT are caught too) into a file for
// the scope; text() reads what was written.
class CapturedStdout {
 public:
  explicit CapturedStdout(std::filesystem::path file) : m_file(std::move(file)) {
    std::fflush(stdout);
    m_saved = dup(1);
    const int fd = open(m_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    close(fd);
  }
  ~CapturedStdout() { restore(); }
  CapturedStdout(const CapturedStdout&) = delete;
  CapturedStdout& operator=(const CapturedStdout&) = delete;
  std::string text() {
    restore();
    return read_text(m_file);
  }

 private:
  void restore() {
    if (m_saved < 0) return;
    std::fflush(stdout);
    std::cout.flush();
    dup2(m_saved, 1);
    close(m_saved);
    m_saved = -1;
  }
  std::filesystem::path m_file;
  int m_saved = -1;
};

// Sets an environment variable for the scope.
class EnvOverride {
 public:
  EnvOverride(const char* name, const std::string& value) : m_name(name) {
    if (const char* old = std::getenv(name)) m_old = old;
    setenv(name, value.c_str(), 1);
  }
  ~EnvOverride() {
    if (m_old) {
      setenv(m_name, m_old->c_str(), 1);
    } else {
      unsetenv(m_name);
    }
  }
  EnvOverride(const EnvOverride&) = delete;
  EnvOverride& operator=(const EnvOverride&) = delete;

 private:
  const char* m_name;
  std::optional<std::string> m_old;
};

bool have_gnuplot() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

// A coarse orbit-raising solution as written by --json, for warm starts.
const nlohmann::json& coarse_solution() {
  static const nlohmann::json j = [] {
    const sens_test::TempDir tmp;
    const std::string file = (tmp.path() / "coarse.json").string();
    EXPECT_EQ(run({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--json", file}), 0);
    nlohmann::json out;
    std::ifstream(file) >> out;
    return out;
  }();
  return j;
}

}  // namespace

TEST(OcpCli, SolvesWritesJsonAndWarmStartsFromIt) {
  const sens_test::TempDir tmp;  // removed at the end, also when an assertion fails
  const std::filesystem::path& dir = tmp.path();
  const std::string coarse = (dir / "coarse.json").string();
  ASSERT_EQ(run({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--json", coarse}), 0);
  nlohmann::json j;
  std::ifstream(coarse) >> j;
  for (const char* key : {"problem", "nodes", "objective", "tf", "iterations", "cpu_seconds", "status", "discrepancy",
                          "t", "states", "controls", "costates"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["problem"], "orbit_raising");
  EXPECT_EQ(j["nodes"], 12);
  EXPECT_EQ(j["t"].size(), 13u);
  EXPECT_EQ(j["states"][0].size(), 4u);
  EXPECT_TRUE(j["discrepancy"].contains("mean") && j["discrepancy"].contains("max"));
  const std::string fine = (dir / "fine.json").string();
  ASSERT_EQ(run({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "24", "--warm-start", coarse, "--hessian",
                 "lbfgs", "--jacobian", "complex-step", "--json", fine}),
            0);
  nlohmann::json k;
  std::ifstream(fine) >> k;
  // The optimum from an indirect (Pontryagin) shooting solution, tests/ocp/test_solve.cpp.
  EXPECT_NEAR(j["objective"].get<double>(), -0.31933103767, 1e-4);
  EXPECT_NEAR(k["objective"].get<double>(), -0.31933103767, 1e-6);
  EXPECT_EQ(k["jacobian"], "complex-step");
  EXPECT_EQ(k["hessian"], "lbfgs");
  // The multipliers written to the JSON are read back: a primal-dual warm start (exact Hessian)
  // needs a few iterations, a primal-only one more.
  ASSERT_TRUE(j.contains("multipliers"));
  for (const char* key :
       {"path", "state_lower", "state_upper", "control_lower", "control_upper", "tf_lower", "tf_upper"})
    EXPECT_TRUE(j["multipliers"].contains(key)) << key;
  const std::string dual = (dir / "dual.json").string(), primal = (dir / "primal.json").string();
  ASSERT_EQ(
      run({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "36", "--warm-start", coarse, "--json", dual}), 0);
  ASSERT_EQ(run({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "36", "--warm-start", coarse,
                 "--warm-start-multipliers", "off", "--json", primal}),
            0);
  nlohmann::json d, p;
  std::ifstream(dual) >> d;
  std::ifstream(primal) >> p;
  EXPECT_NEAR(d["objective"].get<double>(), -0.31933103767, 1e-6);
  EXPECT_LT(d["iterations"].get<int>(), p["iterations"].get<int>());
}

TEST(OcpCli, NonConvergenceExitsNonZero) {
  EXPECT_EQ(run({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--ipopt", "max_iter=1"}), 3);
}

TEST(OcpCli, RefusesBadInputSayingWhatIsAccepted) {
  struct Refused {
    std::vector<std::string> args;
    std::string message;
  };
  const Refused cases[] = {
      {{"ocp", "solve", "--problem", "rocket", "--nodes", "10"},
       "--problem: unknown problem 'rocket'; accepted: shuttle, orbit_raising"},
      {{"ocp", "solve", "--problem", "shuttle", "--nodes", "2"}, "--nodes must be >= 3, but a value of 2 was given"},
      {{"ocp", "solve", "--problem", "shuttle", "--nodes", "10", "--jacobian", "cd4"},
       "unknown Jacobian scheme 'cd4'; accepted: dual, cd3, cd5, cd7, complex-step"},
      {{"ocp", "solve", "--problem", "shuttle", "--nodes", "10", "--hessian", "bfgs"},
       "unknown Hessian mode 'bfgs'; accepted: exact, lbfgs"},
      {{"ocp", "solve", "--problem", "shuttle", "--nodes", "10", "--heating-limit", "maybe"},
       "--heating-limit: 'maybe' is not accepted; accepted: on, off"},
      {{"ocp", "solve", "--problem", "shuttle", "--nodes", "10", "--warm-start-multipliers", "yes"},
       "--warm-start-multipliers: 'yes' is not accepted; accepted: on, off"},
      {{"ocp", "solve", "--problem", "shuttle", "--nodes", "10", "--ipopt", "tol"},
       "--ipopt 'tol': expected KEY=VALUE, e.g. print_level=5"},
      {{"ocp", "solve", "--problem", "orbit_raising", "--nodes", "10", "--ipopt", "no_such=1"},
       "IPOPT has no option 'no_such' (see IPOPT's options reference)"},
  };
  for (const Refused& c : cases) EXPECT_EQ(error_of(c.args), c.message) << c.args.back();
}

TEST(OcpCli, RefusesBadWarmStartsNamingTheFileAndTheKey) {
  const sens_test::TempDir tmp;
  const std::string file = (tmp.path() / "warm.json").string();
  auto refused = [&](const nlohmann::json& j) {
    std::ofstream(file) << j.dump();
    return error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "16", "--warm-start", file});
  };
  const std::string at = "--warm-start '" + file + "': ";
  nlohmann::json j = coarse_solution();
  j["nodes"] = 1e12;
  EXPECT_EQ(refused(j), at + "key 'nodes': expected a whole number in [1, 2147483646], but 1000000000000.0 was given");
  j["nodes"] = 20.7;
  EXPECT_EQ(refused(j), at + "key 'nodes': expected a whole number in [1, 2147483646], but 20.7 was given");
  j["nodes"] = -3;
  EXPECT_EQ(refused(j), at + "key 'nodes': expected a whole number in [1, 2147483646], but -3 was given");
  j["nodes"] = "12";
  EXPECT_EQ(refused(j), at + "key 'nodes': expected a whole number, but a string was given");
  j = coarse_solution();
  j["t"][3] = j["t"][2];
  EXPECT_EQ(refused(j), at + "key 't': the values must increase strictly, but t[3] = " +
                            nlohmann::json(j["t"][3]).dump() + " follows t[2] = " + nlohmann::json(j["t"][2]).dump());
  j = coarse_solution();
  j["states"][2][1] = "x";
  EXPECT_EQ(refused(j), at + "key 'states[2][1]': expected a number, but a string was given");
  j = coarse_solution();
  j["states"][4].erase(0);
  EXPECT_EQ(refused(j), at + "key 'states[4]': expected 4 values, but 3 were given");
  j = coarse_solution();
  j["t"].erase(0);
  EXPECT_EQ(refused(j), at + "key 't': expected 13 values, but 12 were given");
  j = coarse_solution();
  j.erase("controls");
  EXPECT_EQ(refused(j), at + "key 'controls': missing");
  j = coarse_solution();
  j["multipliers"]["state_lower"] = nullptr;
  EXPECT_EQ(refused(j), at + "key 'multipliers.state_lower': expected an array of rows, but null was given");
  j = coarse_solution();
  j["problem"] = "shuttle";
  EXPECT_EQ(refused(j),
            at + "key 'problem': the file holds a solution of 'shuttle', but this is a 'orbit_raising' solve");
  std::ofstream(file) << "{\"nodes\": 12,";
  EXPECT_EQ(error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "16", "--warm-start", file})
                .rfind("--warm-start '" + file + "': not valid JSON (", 0),
            0u);
  const std::string missing = (tmp.path() / "missing.json").string();
  EXPECT_EQ(error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "16", "--warm-start", missing}),
            "--warm-start: cannot read '" + missing + "': No such file or directory");
}

TEST(OcpCli, RefusesANodeCountBeyondTheMemory) {
  const std::string e = error_of({"ocp", "solve", "--problem", "shuttle", "--nodes", "100000"});
  EXPECT_EQ(e.rfind("'shuttle' on 100000 nodes would need about ", 0), 0u) << e;
  EXPECT_NE(e.find(" GiB of memory for the transcription and IPOPT (docs/ocp.md, \"Memory\"), more than the limit of "),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("(this machine's physical memory); use fewer nodes"), std::string::npos) << e;
  // The paper's 300 nodes are far below it.
  const sens::ocp::OcpProblem shuttle = sens::ocp::make_problem(sens::Registry({SENS_TEST_PLUGIN_DIR}), "shuttle");
  EXPECT_LT(sens::ocp::estimated_memory_bytes(shuttle, 300), 1e9);
  EXPECT_GT(sens::ocp::estimated_memory_bytes(shuttle, 100000), 1e13);
}

// IPOPT answered an out-of-range value by printing the option's documentation on standard output.
TEST(OcpCli, AnIpoptValueOutOfRangeIsOneErrorAndNothingOnStandardOutput) {
  const sens_test::TempDir tmp;
  CapturedStdout out(tmp.path() / "stdout");
  const std::string e = error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--ipopt", "tol=-1"});
  const std::string printed = out.text();
  EXPECT_EQ(e, "IPOPT option tol: expected a number in (0, inf), but '-1' was given (see IPOPT's options reference)");
  EXPECT_EQ(printed, "");
  EXPECT_EQ(error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--ipopt", "max_iter=-5"}),
            "IPOPT option max_iter: expected an integer in [0, inf), but '-5' was given (see IPOPT's options "
            "reference)");
  EXPECT_EQ(
      error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--ipopt", "mu_strategy=sometimes"}),
      "IPOPT option mu_strategy: expected one of monotone, adaptive, but 'sometimes' was given (see IPOPT's options "
      "reference)");
  EXPECT_EQ(error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--ipopt", "tol=1e-6", "--ipopt",
                      "tol=1e-9"}),
            "--ipopt: 'tol' is given twice; give each key once");
}

TEST(OcpCli, OutputsAreCheckedBeforeTheSolveAndNeverAnInput) {
  const sens_test::TempDir tmp;
  const std::string warm = (tmp.path() / "warm.json").string();
  std::ofstream(warm) << coarse_solution().dump();
  EXPECT_EQ(
      error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "16", "--warm-start", warm, "--json", warm}),
      "--json: '" + warm + "' is an input of this command ('" + warm + "'); refusing to overwrite it");
  EXPECT_EQ(read_text(warm), coarse_solution().dump());
  EXPECT_EQ(error_of({"ocp", "solve", "--problem", "shuttle", "--nodes", "300", "--json", "/nonexistent/s.json"}),
            "--json: cannot write '/nonexistent/s.json': folder '/nonexistent': No such file or directory");
  EXPECT_EQ(error_of({"ocp", "solve", "--problem", "shuttle", "--nodes", "300", "--plots", warm}),
            "--plots: '" + warm + "' exists and is not a folder");
  EXPECT_EQ(entries(tmp.path()), std::vector<std::string>{"warm.json"});
}

// The folder was pasted into a shell command.
TEST(OcpCli, PlotFolderNamesAreNotShellCode) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const sens_test::TempDir tmp;
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(tmp.path());
  for (const std::string name : {"Bob's plots", "'$(touch pwned)'"}) {
    EXPECT_EQ(run({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--plots", name}), 0) << name;
    const auto files = entries(tmp.path() / name);
    EXPECT_EQ(files, (std::vector<std::string>{"controls.png", "discrepancy.png", "ground_track.png", "interpolant.dat",
                                               "nodes.dat", "plots.gp", "states.png"}))
        << name;
  }
  const auto made = entries(tmp.path());
  std::filesystem::current_path(cwd);
  EXPECT_EQ(made, (std::vector<std::string>{"'$(touch pwned)'", "Bob's plots"}));
}

// Time axes labelled, angles in degrees, the heating rate against its limit, the
// discrepancy on a log scale.
TEST(OcpCli, PlotsShowUnitsDegreesAndTheHeatingLimit) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const sens_test::TempDir tmp;
  const auto dir = tmp.path() / "plots";
  run({"ocp", "solve", "--problem", "shuttle", "--nodes", "30", "--ipopt", "max_iter=40", "--plots", dir.string()});
  ASSERT_TRUE(std::filesystem::exists(dir / "outputs.png"));
  const std::string gp = read_text(dir / "plots.gp");
  EXPECT_NE(gp.find("set xlabel 't [s]'"), std::string::npos) << gp;
  EXPECT_EQ(gp.find("[rad]"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set ylabel 'gamma [deg]'\nplot 'interpolant.dat' u 1:($6*180/pi)"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set ylabel 'alpha [deg]'"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set output 'outputs.png'"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set ylabel 'heating rate q [BTU/ft^2/s]'"), std::string::npos) << gp;
  EXPECT_NE(gp.find(", 70 w l dt 2 lw 2"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set output 'discrepancy.png'\nset logscale y"), std::string::npos) << gp;
}

// The --json file stayed behind when --plots failed. Now all outputs are committed together
// or not at all; the folder --plots created is removed too.
TEST(OcpCli, AFailedPlotLeavesNothingBehind) {
  const sens_test::TempDir tmp, bin;
  const auto fake = bin.path() / "gnuplot";
  std::ofstream(fake) << "#!/bin/sh\necho 'gnuplot: this one always fails' >&2\nexit 1\n";
  chmod(fake.c_str(), 0755);
  const EnvOverride path("PATH", bin.path().string() + ":" + std::getenv("PATH"));
  const std::string json = (tmp.path() / "s.json").string(), plots = (tmp.path() / "plots").string();
  EXPECT_EQ(error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--json", json, "--plots", plots}),
            "--plots: gnuplot failed (exit status 1): gnuplot: this one always fails");
  EXPECT_TRUE(entries(tmp.path()).empty());
  // Without gnuplot at all, --plots is refused before the solve.
  const EnvOverride none("PATH", bin.path().string() + "/nothing");
  EXPECT_EQ(error_of({"ocp", "solve", "--problem", "orbit_raising", "--nodes", "12", "--plots", plots}),
            "--plots needs gnuplot, which is not on PATH (Debian: apt-get install gnuplot)");
}
