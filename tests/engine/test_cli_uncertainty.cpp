// `sens uncertainty`, run as the real command: the JSON with the first- and
// second-order maps and the Monte Carlo check, the text summary, the PNG, and bad input refused
// before any work with nothing written.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_test_support.hpp"

namespace {

using namespace sens::test;

const std::string seed_elements = "a=8300,e=0.49,i=35,raan=20,argp=9,nu=0";

std::vector<std::string> uncertainty(std::vector<std::string> more) {
  std::vector<std::string> a = {"uncertainty", "--model", "two_body", "--elements", seed_elements, "--tof", "7525.2"};
  for (auto& e : more) a.push_back(std::move(e));
  return a;
}

TEST(CliUncertainty, JsonHasBothExpansionsAndTheMonteCarloCheck) {
  TempDir dir;
  const CliRun r = run_cli(uncertainty({"--sigma-pos", "1", "--sigma-vel", "0.001", "--monte-carlo", "3000", "--seed",
                                        "7", "--json", "out.json"}),
                           dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("second order (STM+STT)  mean:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Monte Carlo (3000 samples, 0 failed, seed 7, variational)"), std::string::npos) << r.out;
  const auto j = parse_json(read_file(dir / "out.json"));
  EXPECT_EQ(j["backend"], "hyperdual");
  EXPECT_EQ(j["order"], 2);
  EXPECT_EQ(j["covariance0"][0][0], 1.0);
  EXPECT_EQ(j["covariance0"][3][3], 1e-6);
  EXPECT_EQ(j["covariance0"][0][1], 0.0);
  EXPECT_EQ(j["first_order"]["mean"], j["nominal"]["xf"]);
  EXPECT_EQ(j["second_order"]["covariance"].size(), 6u);
  EXPECT_EQ(j["monte_carlo"]["samples"], 3000);
  EXPECT_EQ(j["monte_carlo"]["seed"], 7);
  // After one revolution the second-order mean is far closer to the samples' (whitened: 0.70
  // against 0.03 at 10^4 samples, see test_uncertainty.cpp).
  EXPECT_LT(j["comparison"]["second_order"]["mean_whitened"].get<double>(),
            0.3 * j["comparison"]["first_order"]["mean_whitened"].get<double>());
  // The same seed gives the same samples.
  const CliRun again = run_cli(uncertainty({"--sigma-pos", "1", "--sigma-vel", "0.001", "--monte-carlo", "3000",
                                            "--seed", "7", "--json", "-", "--threads", "1"}),
                               dir.path());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(parse_json(again.out)["monte_carlo"], j["monte_carlo"]);
}

TEST(CliUncertainty, CovarianceFromAFileEqualsTheSigmas) {
  TempDir dir;
  std::string text = "# 1 km, 1 m/s\n";
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 6; ++k) {
      text += k ? "," : "";
      text += i == k ? (i < 3 ? "1" : "1e-6") : "0";
    }
    text += '\n';
  }
  write_file(dir / "p0.csv", text);
  const CliRun a = run_cli(uncertainty({"--covariance", "p0.csv", "--json", "-"}), dir.path());
  const CliRun b = run_cli(uncertainty({"--sigma-pos", "1", "--sigma-vel", "0.001", "--json", "-"}), dir.path());
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(parse_json(a.out)["second_order"], parse_json(b.out)["second_order"]);
  EXPECT_FALSE(parse_json(a.out).contains("monte_carlo"));
}

TEST(CliUncertainty, PlotIsAPng) {
  TempDir dir;
  const CliRun r =
      run_cli(uncertainty({"--sigma-pos", "1", "--sigma-vel", "0.001", "--monte-carlo", "500", "--plot", "cloud.png"}),
              dir.path());
  if (r.exit_code == 1 && r.err.find("needs gnuplot") != std::string::npos) GTEST_SKIP() << "no gnuplot";
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string png = read_file(dir / "cloud.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

struct BadInput {
  std::vector<std::string> args;
  std::string file, text, message;
};

TEST(CliUncertainty, BadInputIsRefusedBeforeAnyWorkAndNothingIsWritten) {
  const std::vector<BadInput> cases = {
      {{"--json", "out.json"},
       "",
       "",
       "give the initial covariance either as --sigma-pos and --sigma-vel or as --covariance FILE"},
      {{"--sigma-pos", "1", "--sigma-vel", "0.001", "--covariance", "p.csv", "--json", "out.json"},
       "p.csv",
       "1\n",
       "give the initial covariance either as --sigma-pos and --sigma-vel or as --covariance FILE"},
      {{"--sigma-pos", "-1", "--sigma-vel", "0.001", "--json", "out.json"},
       "",
       "",
       "--sigma-pos must be positive, but -1 was given"},
      {{"--covariance", "p.csv", "--json", "out.json"},
       "p.csv",
       "1,0\n0,1\n",
       "--covariance p.csv: 2 rows; expected 6 (the state dimension)"},
      {{"--covariance", "p.csv", "--json", "out.json"},
       "p.csv",
       "1 0 0 0 0 0\n0 1 0 0 0 0\n0 0 1 x 0 0\n0 0 0 1 0 0\n0 0 0 0 1 0\n0 0 0 0 0 1\n",
       "--covariance p.csv: line 3, column 4: 'x' is not a decimal number"},
      {{"--covariance", "p.csv", "--json", "out.json"},
       "p.csv",
       "1 0 0 0 0 0\n0 1 0 0 0 0\n0 0 1 0 0 0\n0 0 0 nan 0 0\n0 0 0 0 1 0\n0 0 0 0 0 1\n",
       "--covariance p.csv: line 4, column 4: 'nan' is not a decimal number"},
      {{"--covariance", "p.csv", "--json", "out.json"},
       "p.csv",
       "1 0 0 0 0 0\n0 1 0 0 0 0\n0 0 1 0 0 0\n0 0 0 -1 0 0\n0 0 0 0 1 0\n0 0 0 0 0 1\n",
       "covariance: not positive definite (its Cholesky factorisation failed); a zero variance needs a tiny positive "
       "one "
       "instead"},
      {{"--sigma-pos", "1", "--sigma-vel", "0.001", "--monte-carlo", "1", "--json", "out.json"},
       "",
       "",
       "--monte-carlo needs at least 2 samples for a covariance, but 1 was given"},
      {{"--sigma-pos", "1", "--sigma-vel", "0.001", "--plane", "ab", "--json", "out.json"},
       "",
       "",
       "--plane: expected rt, xy, xz or yz, but 'ab' was given"},
  };
  for (const auto& c : cases) {
    TempDir dir;
    if (!c.file.empty()) write_file(dir / c.file, c.text);
    const CliRun r = run_cli(uncertainty(c.args), dir.path());
    EXPECT_EQ(r.exit_code, 1) << c.message;
    std::string expected = "sens: error: ";
    expected += c.message;
    expected += '\n';
    EXPECT_EQ(r.err, expected);
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(dir / "out.json")) << c.message;
  }
}

}  // namespace
