// `sens ocp solve` through its CLI11 definition: JSON keys, warm start from that JSON, and the
// exact messages of refused input.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sens/error.hpp>
#include <sens/plugin/registry.hpp>
#include <string>
#include <vector>

#include "ocp_command.hpp"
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
