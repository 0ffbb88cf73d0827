// The `sens` command line end to end: list, propagate (JSON keys, bit-exact doubles), validate,
// and every bad input giving a non-zero exit, one line on stderr naming the bad value, and no
// output file.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sens/elements.hpp>
#include <sens/engine.hpp>
#include <sens/plugin/registry.hpp>
#include <set>

#include "cli_test_support.hpp"
#include "sens_test/reference_orbit.hpp"

namespace {

using namespace sens;
using namespace sens::test;
using nlohmann::json;

// The reference orbit (sens_test/reference_orbit.hpp) as `--elements`: "a=8300,e=0.49,i=35,...".
const std::string seed_elements =
    fmt::format("a={},e={},i={},raan={},argp={},nu={}", sens_test::seed_orbit.a, sens_test::seed_orbit.e,
                sens_test::seed_orbit.i_deg, sens_test::seed_orbit.raan_deg, sens_test::seed_orbit.argp_deg,
                sens_test::seed_orbit.nu_deg);

std::set<std::string> keys_of(const json& j) {
  std::set<std::string> out;
  for (const auto& [k, v] : j.items()) out.insert(k);
  return out;
}

void expect_bits_equal(double a, double b, const std::string& where) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b))
      << where << ": " << fmt::format("{} vs {}", a, b);
}

void expect_vector_bits(const json& j, const std::vector<double>& v, const std::string& where) {
  ASSERT_TRUE(j.is_array()) << where;
  ASSERT_EQ(j.size(), v.size()) << where;
  for (std::size_t i = 0; i < v.size(); ++i)
    expect_bits_equal(j[i].get<double>(), v[i], fmt::format("{}[{}]", where, i));
}

// ---- list ---------------------------------------------------------------------------------------

TEST(Cli, ListText) {
  TempDir dir;
  const CliRun r = run_cli({"list"}, dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("plugins on " + plugin_dir.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("model    two_body"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("backend  variational"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("  problem  "), std::string::npos) << r.out;  // no broken plugin files
}

TEST(Cli, ListJson) {
  TempDir dir;
  const CliRun r = run_cli({"list", "--json"}, dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json j = parse_json(r.out);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(keys_of(j), (std::set<std::string>{"models", "backends", "methods", "shadowed", "problems"}));
  EXPECT_TRUE(j["shadowed"].empty()) << j["shadowed"].dump();
  EXPECT_TRUE(j["problems"].empty()) << j["problems"].dump();
  const json* two_body = nullptr;
  for (const auto& m : j["models"])
    if (m["name"] == "two_body") two_body = &m;
  ASSERT_NE(two_body, nullptr) << r.out;
  EXPECT_EQ((*two_body)["state_dim"], 6);
  EXPECT_EQ((*two_body)["control_dim"], 0);
  EXPECT_EQ((*two_body)["path"], model_plugin("two_body").string());
  ASSERT_EQ((*two_body)["parameters"].size(), 1u);
  EXPECT_EQ((*two_body)["parameters"][0]["name"], "mu");
  EXPECT_EQ((*two_body)["parameters"][0]["default"].get<double>(), 398600.4418);
  EXPECT_EQ((*two_body)["state_names"], json::array({"x", "y", "z", "vx", "vy", "vz"}));
  EXPECT_EQ((*two_body)["state_units"][3], "km/s");
  EXPECT_EQ((*two_body)["control_names"], json::array());
  const json* variational = nullptr;
  for (const auto& b : j["backends"])
    if (b["name"] == "variational") variational = &b;
  ASSERT_NE(variational, nullptr) << r.out;
  EXPECT_EQ((*variational)["orders"], json::array({0, 1, 2}));
  EXPECT_EQ((*variational)["exact"], true);
  ASSERT_EQ((*variational)["options"].size(), 1u);
  EXPECT_EQ((*variational)["options"][0]["name"], "rhs");
  EXPECT_EQ((*variational)["options"][0]["default"], "explicit");
  // The integration methods (--method), the default first.
  ASSERT_EQ(j["methods"].size(), 2u) << j["methods"].dump();
  EXPECT_EQ(j["methods"][0]["name"], "rk87");
  EXPECT_EQ(j["methods"][0]["default"], true);
  EXPECT_EQ(j["methods"][0]["stages"], 13);
  EXPECT_EQ(j["methods"][0]["order"], 8);
  EXPECT_EQ(j["methods"][1]["name"], "verner98");
  EXPECT_EQ(j["methods"][1]["default"], false);
  EXPECT_EQ(j["methods"][1]["stages"], 16);
  EXPECT_EQ(j["methods"][1]["order"], 9);
  EXPECT_EQ(j["methods"][1]["embedded_order"], 8);
}

TEST(Cli, ListTextShowsTheMethods) {
  TempDir dir;
  const CliRun r = run_cli({"list"}, dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("method   rk87"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("method   verner98"), std::string::npos) << r.out;
}

// --method verner98: the library's result with IntegratorOptions::method = verner98, bit for bit,
// and not RK8(7)13M's.
TEST(Cli, PropagateWithMethodVerner98IsTheLibrarysVerner98Run) {
  TempDir dir;
  const CliRun r = run_cli(
      propagate_two_body({"--elements", seed_elements, "--tof", "7000", "--method", "verner98", "--json", "out.json"}),
      dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json(read_file(dir / "out.json"));
  const Registry reg({plugin_dir});
  const auto d = reg.load_model("two_body");
  const auto b = reg.load_backend("variational");
  Problem p;
  p.x0 = sens_test::seed_state();
  p.tf = 7000.0;
  p.order = 1;
  p.integrator.method = Method::verner98;
  const Result verner = sens::propagate(*d, *b, p);
  expect_vector_bits(j["xf"], verner.xf, "xf");
  EXPECT_EQ(j["steps"].get<long>(), verner.steps);
  p.integrator.method = Method::rk87;
  const Result rk87 = sens::propagate(*d, *b, p);
  EXPECT_NE(j["steps"].get<long>(), rk87.steps);
  // --method rk87 is the default.
  const CliRun d87 = run_cli(
      propagate_two_body({"--elements", seed_elements, "--tof", "7000", "--method", "rk87", "--json", "rk87.json"}),
      dir.path());
  ASSERT_EQ(d87.exit_code, 0) << d87.err;
  expect_vector_bits(parse_json(read_file(dir / "rk87.json"))["xf"], rk87.xf, "xf (rk87)");
}

TEST(Cli, ValidateTakesTheMethod) {
  TempDir dir;
  const CliRun r = run_cli({"validate", "--model", "two_body", "--backends", "variational,dual", "--elements",
                            seed_elements, "--tof", "7000", "--method", "verner98"},
                           dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

// ---- propagate ----------------------------------------------------------------------------------

TEST(Cli, PropagateJsonHasTheDocumentedKeysAndBitExactDoubles) {
  TempDir dir;
  const CliRun r =
      run_cli(propagate_two_body({"--elements", seed_elements, "--tof", "7000", "--order", "2", "--json", "out.json"}),
              dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("model two_body  backend variational  order 2"), std::string::npos) << r.out;
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.json"});  // no temporary left behind
  const json j = parse_json(read_file(dir / "out.json"));
  EXPECT_EQ(keys_of(j), (std::set<std::string>{"model", "backend", "order", "status", "t0", "tf", "x0", "xf", "stm",
                                               "stt", "steps", "rejected_steps", "rhs_evaluations", "seconds"}));
  EXPECT_EQ(j["status"], "success");
  EXPECT_EQ(j["model"], "two_body");
  EXPECT_EQ(j["backend"], "variational");
  EXPECT_EQ(j["order"], 2);
  EXPECT_EQ(j["t0"].get<double>(), 0.0);
  EXPECT_EQ(j["tf"].get<double>(), 7000.0);
  EXPECT_GE(j["seconds"].get<double>(), 0.0);
  ASSERT_EQ(j["stm"].size(), 6u);
  ASSERT_EQ(j["stt"].size(), 6u);

  // The same problem through the library, in this process: every double must match bit for bit.
  const Registry reg({plugin_dir});
  const auto d = reg.load_model("two_body");
  const auto b = reg.load_backend("variational");
  Problem p;
  p.x0 = sens_test::seed_state();  // degrees times pi / 180, as the CLI converts them
  p.tf = 7000.0;
  p.order = 2;
  const Result res = sens::propagate(*d, *b, p);
  expect_vector_bits(j["x0"], p.x0, "x0");
  expect_vector_bits(j["xf"], res.xf, "xf");
  for (int i = 0; i < 6; ++i) {
    expect_vector_bits(j["stm"][i], std::vector<double>(res.stm.begin() + i * 6, res.stm.begin() + i * 6 + 6),
                       fmt::format("stm[{}]", i));
    ASSERT_EQ(j["stt"][i].size(), 6u);
    for (int k = 0; k < 6; ++k) {
      const auto first = res.stt.begin() + (i * 6 + k) * 6;
      expect_vector_bits(j["stt"][i][k], std::vector<double>(first, first + 6), fmt::format("stt[{}][{}]", i, k));
    }
  }
  EXPECT_EQ(j["steps"], res.steps);
  EXPECT_EQ(j["rejected_steps"], res.rejected_steps);
  EXPECT_EQ(j["rhs_evaluations"], res.rhs_evaluations);
  EXPECT_GT(res.steps, 0);

  // A second run to standard output gives the same object (the timing aside).
  const CliRun r2 = run_cli(
      propagate_two_body({"--elements", seed_elements, "--tof", "7000", "--order", "2", "--json", "-"}), dir.path());
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  json j2 = parse_json(r2.out);  // stdout is the JSON alone
  json j1 = j;
  j1.erase("seconds");
  j2.erase("seconds");
  EXPECT_EQ(j1, j2);
}

TEST(Cli, PropagateEchoesTheStateBitExactly) {
  TempDir dir;
  const std::vector<double> x0 = {7000.123456789012, 0.1, 1.0 / 3.0, -1e-300, 7.5 + 1e-15, std::numbers::pi / 1000.0};
  const std::string state = fmt::format("{}", fmt::join(x0, ","));
  const CliRun r =
      run_cli(propagate_two_body({"--state", state, "--tof", "100", "--t0", "50.25", "--json", "-"}), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json(r.out);
  expect_vector_bits(j["x0"], x0, "x0");
  EXPECT_EQ(j["t0"].get<double>(), 50.25);
  EXPECT_EQ(j["tf"].get<double>(), 150.25);
  EXPECT_EQ(j["order"], 1);  // the default
  EXPECT_TRUE(j.contains("stm"));
  EXPECT_FALSE(j.contains("stt"));
}

TEST(Cli, PropagateOrderZeroHasNoStm) {
  TempDir dir;
  const CliRun r =
      run_cli(propagate_two_body({"--state", leo_state, "--tof", "600", "--order", "0", "--json", "-"}), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json(r.out);
  EXPECT_EQ(keys_of(j), (std::set<std::string>{"model", "backend", "order", "t0", "tf", "x0", "xf", "steps",
                                               "rejected_steps", "rhs_evaluations", "seconds", "status"}));
  EXPECT_EQ(j["order"], 0);
  EXPECT_EQ(j["xf"].size(), 6u);
}

TEST(Cli, PropagateZeroAndNegativeTimeOfFlight) {
  TempDir dir;
  const CliRun z =
      run_cli(propagate_two_body({"--state", leo_state, "--tof", "0", "--order", "2", "--json", "-"}), dir.path());
  ASSERT_EQ(z.exit_code, 0) << z.err;
  const json jz = parse_json(z.out);
  EXPECT_EQ(jz["xf"], jz["x0"]);
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k) EXPECT_EQ(jz["stm"][i][k].get<double>(), i == k ? 1.0 : 0.0);
  EXPECT_EQ(jz["steps"], 0);

  const CliRun back =
      run_cli(propagate_two_body({"--state", leo_state, "--tof", "-1500", "--order", "0", "--json", "-"}), dir.path());
  ASSERT_EQ(back.exit_code, 0) << back.err;
  const json jb = parse_json(back.out);
  EXPECT_EQ(jb["tf"].get<double>(), -1500.0);
  const auto xb = jb["xf"].get<std::vector<double>>();
  const CliRun fwd = run_cli(propagate_two_body({"--state", fmt::format("{}", fmt::join(xb, ",")), "--t0", "-1500",
                                                 "--tof", "1500", "--order", "0", "--json", "-"}),
                             dir.path());
  ASSERT_EQ(fwd.exit_code, 0) << fwd.err;
  const auto xf = parse_json(fwd.out)["xf"].get<std::vector<double>>();
  const std::vector<double> x0 = {7000, 0, 0, 0, 7.5, 1};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(xf[i], x0[i], i < 3 ? 1e-8 : 1e-11) << i;
}

TEST(Cli, PropagateTextSummary) {
  TempDir dir;
  const CliRun r = run_cli(propagate_two_body({"--state", leo_state, "--tof", "600"}), dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out.rfind("model two_body  backend variational  order 1\n", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("\nxf: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stm (dxf/dx0):"), std::string::npos) << r.out;
  EXPECT_TRUE(dir.entries().empty());
}

// ---- validate -----------------------------------------------------------------------------------

TEST(Cli, ValidatePrintsTheTableAndExitsZeroWhenBackendsAgree) {
  TempDir dir;
  const CliRun r = run_cli({"validate", "--model", "two_body", "--backends", "variational,variational", "--order", "2",
                            "--elements", seed_elements, "--tof", "3000"},
                           dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 6u) << r.out;
  EXPECT_EQ(lines[0].rfind("model two_body  order 2  reference variational  tolerance 1e-12", 0), 0u) << r.out;
  // Which reference, and why it is one: the explicit variational equations.
  EXPECT_EQ(lines[1].rfind("reference variational: explicit variational equations", 0), 0u) << lines[1];
  for (const char* col : {"backend", "order", "seconds", "xf", "stm", "stt", "status"})
    EXPECT_NE(lines[2].find(col), std::string::npos) << col << " in " << lines[2];
  EXPECT_EQ(lines[3].rfind("variational", 0), 0u) << lines[3];
  EXPECT_NE(lines[3].find("reference"), std::string::npos) << lines[3];
  EXPECT_EQ(lines[4].rfind("variational", 0), 0u) << lines[4];
  EXPECT_NE(lines[4].find("0.000e+00"), std::string::npos) << lines[4];
  EXPECT_NE(lines[4].find(" ok"), std::string::npos) << lines[4];
  EXPECT_EQ(lines[5], "all exact backends agree within the tolerance");
}

TEST(Cli, ValidateJson) {
  TempDir dir;
  const CliRun r = run_cli({"validate", "--model", "two_body", "--backends", "variational,variational", "--elements",
                            seed_elements, "--tof", "3000", "--json", "cmp.json"},
                           dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("all exact backends agree within the tolerance"), std::string::npos) << r.out;
  const json j = parse_json(read_file(dir / "cmp.json"));
  EXPECT_EQ(keys_of(j), (std::set<std::string>{"model", "order", "reference", "reference_note", "tolerance",
                                               "rounding_bound", "limit", "backends", "pass"}));
  EXPECT_EQ(j["limit"].get<double>(), 1e-12);  // a short run: the bound is below the tolerance
  EXPECT_EQ(j["pass"], true);
  EXPECT_EQ(j["order"], 1);
  EXPECT_EQ(j["tolerance"].get<double>(), 1e-12);
  ASSERT_EQ(j["backends"].size(), 2u);
  EXPECT_EQ(j["backends"][1]["xf"].get<double>(), 0.0);
  EXPECT_EQ(j["backends"][1]["stm"].get<double>(), 0.0);
  EXPECT_FALSE(j["backends"][1].contains("stt"));
}

// A first-order backend in an order-2 comparison runs at order 1 and is compared on the STM (dual
// and hyperdual agree with the explicit variational equations to rounding).
TEST(Cli, ValidateRunsEachBackendAtItsHighestOrder) {
  TempDir dir;
  const CliRun r = run_cli({"validate", "--model", "two_body", "--backends", "variational,dual,hyperdual", "--order",
                            "2", "--elements", seed_elements, "--tof", "3000", "--json", "cmp.json"},
                           dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json j = parse_json(read_file(dir / "cmp.json"));
  ASSERT_EQ(j["backends"].size(), 3u);
  EXPECT_EQ(j["backends"][1]["backend"], "dual");
  EXPECT_EQ(j["backends"][1]["order"], 1);
  EXPECT_LT(j["backends"][1]["stm"].get<double>(), 1e-14);
  EXPECT_FALSE(j["backends"][1].contains("stt"));
  EXPECT_EQ(j["backends"][2]["order"], 2);
  EXPECT_LT(j["backends"][2]["stm"].get<double>(), 1e-14);
  EXPECT_LT(j["backends"][2]["stt"].get<double>(), 1e-14);
  EXPECT_EQ(j["backends"][1]["lineage"], "forward-mode propagation");
}

// After 100 revolutions of the seed orbit `parallel` and `dual` differ by the
// rounding of the same discrete map (several 1e-12); at the default tolerance validate passes
// because it checks against the run's rounding bound, 16 eps per step, and says so. With
// --no-rounding-bound the bare 1e-12 fails.
TEST(Cli, ValidateChecksAgainstTheRoundingBoundOfTheRun) {
  TempDir dir;
  const std::string tof =
      std::to_string(100 * 2 * 3.14159265358979323846 * std::sqrt(std::pow(8300.0, 3) / 398600.4418));
  const CliRun r = run_cli({"validate", "--model", "two_body", "--backends", "dual,parallel", "--elements",
                            seed_elements, "--tof", tof, "--json", "cmp.json"},
                           dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 6u) << r.out;
  EXPECT_NE(lines[0].find("tolerance 1e-12, rounding bound "), std::string::npos) << lines[0];
  EXPECT_EQ(lines[5], "all exact backends agree within the rounding bound");
  const json j = parse_json(read_file(dir / "cmp.json"));
  const double steps = j["backends"][0]["steps"].get<double>();
  EXPECT_GT(steps, 14000);
  EXPECT_DOUBLE_EQ(j["rounding_bound"].get<double>(), 16 * 2.220446049250313e-16 * steps);
  EXPECT_EQ(j["limit"].get<double>(), j["rounding_bound"].get<double>());
  EXPECT_GT(j["backends"][1]["stm"].get<double>(), 1e-12);  // what the bound is for
  EXPECT_LE(j["backends"][1]["stm"].get<double>(), j["limit"].get<double>());

  const CliRun bare = run_cli({"validate", "--model", "two_body", "--backends", "dual,parallel", "--elements",
                               seed_elements, "--tof", tof, "--no-rounding-bound"},
                              dir.path());
  EXPECT_EQ(bare.exit_code, 2) << bare.out << bare.err;
  EXPECT_NE(bare.out.find("some exact backends differ by more than the tolerance"), std::string::npos) << bare.out;
}

TEST(Cli, ValidateExitsNonZeroOnAMismatch) {
  // The test backend `skewed` claims to be exact but is off by 1e-9 in one STM entry.
  TempDir dir;
  const std::string skewed = (bad_plugin_dir / "sens-backend-skewed.so").string();
  const CliRun r = run_cli({"validate", "--model", "two_body", "--backends", "variational," + skewed, "--elements",
                            seed_elements, "--tof", "600", "--json", "cmp.json"},
                           dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 6u) << r.out;
  EXPECT_EQ(lines[4].rfind("skewed", 0), 0u) << lines[4];
  EXPECT_NE(lines[4].find("MISMATCH"), std::string::npos) << lines[4];
  EXPECT_EQ(lines[5], "some exact backends differ by more than the tolerance");
  const json j = parse_json(read_file(dir / "cmp.json"));
  EXPECT_EQ(j["pass"], false);
  ASSERT_EQ(j["backends"].size(), 2u);
  EXPECT_EQ(j["backends"][1]["pass"], false);
  EXPECT_EQ(j["backends"][1]["xf"].get<double>(), 0.0);
  EXPECT_GT(j["backends"][1]["stm"].get<double>(), 1e-12);
  // With a tolerance above the skew it passes.
  const CliRun ok = run_cli({"validate", "--model", "two_body", "--backends", "variational," + skewed, "--elements",
                             seed_elements, "--tof", "600", "--tolerance", "1e-6"},
                            dir.path());
  EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
}

// ---- bad input ----------------------------------------------------------------------------------

struct BadInput {
  const char* label;
  std::vector<std::string> args;
  std::vector<std::string> expected;  // each must appear in the one stderr line
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.label; }

std::vector<std::string> propagate_with(std::vector<std::string> extra, bool add_state = true) {
  std::vector<std::string> a = propagate_two_body({"--tof", "600", "--json", "out.json"});
  if (add_state) {
    a.push_back("--state");
    a.push_back(leo_state);
  }
  for (auto& e : extra) a.push_back(std::move(e));
  return a;
}

std::vector<std::string> propagate_elements(const std::string& elements, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = propagate_two_body({"--tof", "600", "--json", "out.json", "--elements", elements});
  for (auto& e : extra) a.push_back(std::move(e));
  return a;
}

std::vector<BadInput> bad_inputs() {
  const std::string bad = bad_plugin_dir.string();
  const std::string two_body_so = model_plugin("two_body").string();
  auto with_state = [](const std::string& state) {
    return propagate_two_body({"--state", state, "--tof", "600", "--json", "out.json"});
  };
  return {
      {"unknown_model",
       {"propagate", "--model", "nope", "--backend", "variational", "--state", leo_state, "--tof", "600", "--json",
        "out.json"},
       {"unknown model 'nope'; available: ", "two_body"}},
      {"unknown_backend",
       {"propagate", "--model", "two_body", "--backend", "nope", "--state", leo_state, "--tof", "600", "--json",
        "out.json"},
       {"unknown backend 'nope'; available: ", "variational"}},
      {"unknown_backend_in_validate",
       {"validate", "--model", "two_body", "--backends", "variational,nope", "--state", leo_state, "--tof", "600",
        "--json", "out.json"},
       {"unknown backend 'nope'; available: ", "variational"}},
      {"state_too_short",
       propagate_two_body({"--state", "7000,0,0,0,7.5", "--tof", "600", "--json", "out.json"}),
       {"model 'two_body' has a state of 6 components, but 5 were given"}},
      {"malformed_number", with_state("7000,0,0,0,1.2.3,0"), {"--state component 4: '1.2.3' is not a decimal number"}},
      {"nan_in_state", with_state("7000,nan,0,0,7.5,0"), {"--state component 1: 'nan' is not a decimal number"}},
      {"inf_in_state", with_state("7000,0,0,0,7.5,-inf"), {"--state component 5: '-inf' is not a decimal number"}},
      {"overflowing_number", with_state("1e999,0,0,0,7.5,0"), {"--state component 0: '1e999' overflows a double"}},
      {"zero_tolerances", propagate_with({"--rtol", "0", "--atol", "0"}), {"rtol and atol must not both be 0"}},
      {"negative_rtol",
       propagate_with({"--rtol", "-1e-12"}),
       {"rtol must be a finite number >= 0 (the relative tolerance), but a value of -1e-12 was given"}},
      {"negative_atol",
       propagate_with({"--atol", "-1"}),
       {"atol must be a finite number >= 0 (the absolute tolerance), but a value of -1 was given"}},
      {"malformed_atol", propagate_with({"--atol", "abc"}), {"--atol: 'abc' is not a decimal number"}},
      {"nan_rtol", propagate_with({"--rtol", "nan"}), {"--rtol: 'nan' is not a decimal number"}},
      {"unsupported_order",
       {"propagate", "--model", "two_body", "--backend", "dual", "--state", leo_state, "--tof", "600", "--order", "2",
        "--json", "out.json"},
       {"backend 'dual' does not compute order 2; it supports order 1; backends that compute order 2: ",
        "variational"}},
      {"missing_plugin_file",
       {"propagate", "--model", "/nonexistent/sens-model-foo.so", "--backend", "variational", "--state", leo_state,
        "--tof", "600", "--json", "out.json"},
       {"plugin file '/nonexistent/sens-model-foo.so' does not exist"}},
      {"plugin_without_entry",
       {"propagate", "--model", bad + "/sens-model-noentry.so", "--backend", "variational", "--state", leo_state,
        "--tof", "600", "--json", "out.json"},
       {"is a shared library but not a sens plugin (it exports no 'sens_plugin_entry' symbol)"}},
      {"plugin_of_another_abi",
       {"propagate", "--model", bad + "/sens-model-abi999.so", "--backend", "variational", "--state", leo_state,
        "--tof", "600", "--json", "out.json"},
       {"was built for sens plugin ABI version 999, but this sens uses version"}},
      {"model_as_backend",
       {"propagate", "--model", "two_body", "--backend", two_body_so, "--state", leo_state, "--tof", "600", "--json",
        "out.json"},
       {"is a model plugin ('two_body'), but a backend was expected"}},
      {"elements_without_mu",
       {"propagate", "--model", bad + "/sens-model-decay.so", "--backend", "variational", "--elements", seed_elements,
        "--tof", "600", "--json", "out.json"},
       {"--elements needs a model whose state is Cartesian position and velocity about a body with parameter mu; "
        "model 'decay' is not; use --state"}},
      {"missing_element",
       propagate_elements("a=8300,e=0.49,i=35,raan=20,argp=9"),
       {"--elements: element 'nu' is missing; give all of a, e, i, raan, argp, nu"}},
      {"unknown_element",
       propagate_elements(seed_elements + ",q=1"),
       {"--elements: unknown element 'q'; expected a, e, i, raan, argp, nu (angles in degrees)"}},
      {"malformed_element",
       propagate_elements("a=8300,e=0.4.9,i=35,raan=20,argp=9,nu=0"),
       {"--elements e: '0.4.9' is not a decimal number"}},
      {"parabolic_elements",
       propagate_elements("a=8300,e=1,i=35,raan=20,argp=9,nu=0"),
       {"eccentricity e = 1 (parabolic orbit) is not supported; use Cartesian --state"}},
      {"negative_a_elliptic",
       propagate_elements("a=-8300,e=0.49,i=35,raan=20,argp=9,nu=0"),
       {"semi-major axis a must be positive for e < 1, but a value of -8300 was given"}},
      {"state_and_elements",
       propagate_elements(seed_elements, {"--state", leo_state}),
       {"give either --state or --elements, not both"}},
      {"no_initial_state",
       propagate_with({}, false),
       {"an initial state is required: give --state x1,...,xn or --elements"}},
      {"unknown_param",
       propagate_with({"--param", "nu=1"}),
       {"model 'two_body' has no parameter 'nu'; its parameters are: mu"}},
      {"malformed_param_value", propagate_with({"--param", "mu=abc"}), {"--param mu: 'abc' is not a decimal number"}},
      {"param_without_value", propagate_with({"--param", "mu"}), {"--param: expected KEY=VALUE, but 'mu' was given"}},
      {"unknown_option",
       propagate_with({"--option", "bogus=1"}),
       {"backend 'variational' has no option 'bogus'; its options are: rhs"}},
      {"bad_option_value",
       propagate_with({"--option", "rhs=sideways"}),
       {"backend 'variational': option rhs must be one of directional|explicit, but 'sideways' was given"}},
      {"integration_failure",
       propagate_two_body({"--state", "7000,0,0,0,0,0", "--tof", "3000", "--json", "out.json"}),
       {"variational: ", " at t = "}},
      {"validate_zero_tolerance",
       {"validate", "--model", "two_body", "--backends", "variational", "--state", leo_state, "--tof", "600",
        "--tolerance", "0", "--json", "out.json"},
       {"--tolerance must be positive, but 0 was given"}},
      {"validate_empty_backend_name",
       {"validate", "--model", "two_body", "--backends", "variational,,dual", "--state", leo_state, "--tof", "600",
        "--json", "out.json"},
       {"--backends: empty backend name in 'variational,,dual'"}},
      // Errors found by the argument parser itself.
      {"malformed_tof",
       propagate_two_body({"--state", leo_state, "--tof", "abc", "--json", "out.json"}),
       {"--tof", "abc"}},
      {"order_out_of_range", propagate_with({"--order", "3"}), {"--order", "3"}},
      {"validate_order_zero",
       {"validate", "--model", "two_body", "--backends", "variational", "--state", leo_state, "--tof", "600", "--order",
        "0", "--json", "out.json"},
       {"--order", "0"}},
      {"missing_tof", propagate_two_body({"--state", leo_state, "--json", "out.json"}), {"--tof"}},
      {"hex_tof",
       propagate_two_body({"--state", leo_state, "--tof", "0x1p10", "--json", "out.json"}),
       {"--tof: '0x1p10' is not a decimal number"}},
      {"hex_time", propagate_with({"--times", "0x10"}), {"--times component 0: '0x10' is not a decimal number"}},
      {"nan_tof",
       propagate_two_body({"--state", leo_state, "--tof", "nan", "--json", "out.json"}),
       {"--tof: 'nan' is not a decimal number"}},
      {"inf_tof",
       propagate_two_body({"--state", leo_state, "--tof", "1e999", "--json", "out.json"}),
       {"--tof: '1e999' overflows a double"}},
      // Values that were taken silently.
      {"empty_tof",
       propagate_two_body({"--state", leo_state, "--tof", "", "--json", "out.json"}),
       {"--tof: expected a number, but an empty value was given"}},
      {"empty_t0", propagate_with({"--t0", ""}), {"--t0: expected a number, but an empty value was given"}},
      {"repeated_param",
       propagate_with({"--param", "mu=398600", "--param", "mu=1"}),
       {"--param: 'mu' is given twice (mu=398600 and mu=1); give each key once"}},
      {"repeated_element",
       propagate_elements("a=8300,e=0.49,i=35,raan=20,argp=9,nu=0,a=7000"),
       {"--elements: 'a' is given twice (a=8300 and a=7000); give each key once"}},
      {"repeated_option",
       propagate_with({"--option", "rhs=explicit", "--option", "rhs=directional"}),
       {"--option: 'rhs' is given twice (rhs=explicit and rhs=directional); give each key once"}},
      {"state_underflowing_to_zero",
       with_state("1e-400,0,0,0,7.5,0"),
       {"--state component 0: '1e-400' underflows to 0 (the smallest normal double is 2.2250738585072014e-308)"}},
      {"state_underflowing_to_a_subnormal",
       with_state("7000,0,0,0,7.5,-1e-310"),
       {"--state component 5: '-1e-310' underflows to the subnormal -1e-310 (the smallest normal double is "
        "2.2250738585072014e-308)"}},
      {"param_underflowing_to_zero",
       propagate_with({"--param", "mu=1e-330"}),
       {"--param mu: '1e-330' underflows to 0"}},
      {"tolerance_given_to_propagate",
       propagate_with({"--tolerance", "1e-10"}),
       {"--tolerance is an option of `sens validate`, not of `sens propagate`; propagate compares nothing"}},
      {"backend_given_to_validate",
       {"validate", "--model", "two_body", "--backend", "dual", "--backends", "variational", "--state", leo_state,
        "--tof", "600", "--json", "out.json"},
       {"--backend is an option of `sens propagate`, not of `sens validate`; validate takes --backends B1,B2,..."}},
      {"unknown_method",
       propagate_with({"--method", "rk45"}),
       {"--method: unknown integration method 'rk45'; the methods are rk87, verner98"}},
      {"unknown_method_in_validate",
       {"validate", "--model", "two_body", "--backends", "variational", "--state", leo_state, "--tof", "600",
        "--method", "Verner98", "--json", "out.json"},
       {"--method: unknown integration method 'Verner98'; the methods are rk87, verner98"}},
      {"max_steps_zero",
       propagate_with({"--max-steps", "0"}),
       {"--max-steps must be an integer in the [1, 9223372036854775807] range, but '0' was given"}},
      {"max_steps_not_a_number",
       propagate_with({"--max-steps", "1e3"}),
       {"--max-steps must be an integer in the [1, 9223372036854775807] range, but '1e3' was given"}},
  };
}

class CliBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliBadInput, FailsWithOneLineNamingTheValueAndNoOutputFile) {
  const BadInput& c = GetParam();
  TempDir dir;
  const CliRun r = run_cli(c.args, dir.path());
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out, "");
  const auto lines = lines_of(r.err);
  EXPECT_EQ(lines.size(), 1u) << "stderr:\n" << r.err;
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0].rfind("sens: error: ", 0), 0u) << lines[0];
  for (const auto& e : c.expected)
    EXPECT_NE(lines[0].find(e), std::string::npos) << "'" << e << "' not in: " << lines[0];
  EXPECT_TRUE(dir.entries().empty()) << "left behind: " << fmt::format("{}", fmt::join(dir.entries(), ", "));
}

INSTANTIATE_TEST_SUITE_P(Inputs, CliBadInput, ::testing::ValuesIn(bad_inputs()),
                         [](const ::testing::TestParamInfo<BadInput>& param_info) {
                           return std::string(param_info.param.label);
                         });

TEST(Cli, TextFileNamedLikeAPlugin) {
  TempDir dir, plugins;
  const auto p = (plugins / "sens-model-x.so").string();
  write_file(p, "This is a text file named like a plugin. " + std::string(100, '-') + "\n");
  const CliRun r = run_cli({"propagate", "--model", p, "--backend", "variational", "--state", leo_state, "--tof", "600",
                            "--json", "out.json"},
                           dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, fmt::format("sens: error: '{}' is not a loadable shared library: {}: invalid ELF header\n", p, p));
  EXPECT_TRUE(dir.entries().empty());
}

TEST(Cli, UnwritableOutputPath) {
  TempDir dir;
  const CliRun r = run_cli(
      propagate_two_body({"--state", leo_state, "--tof", "600", "--json", "/nonexistent/out.json"}), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "sens: error: --json: cannot write '/nonexistent/out.json': folder '/nonexistent': No such file or "
            "directory\n");
  EXPECT_TRUE(dir.entries().empty());
}

}  // namespace

TEST(Cli, PropagateWrtAndTimesGiveDxfDpD2xfDz2AndOutputsBitForBit) {
  TempDir dir;
  const CliRun r = run_cli({"propagate", "--model", "two_body", "--backend", "hyperdual", "--elements", seed_elements,
                            "--tof", "7000", "--order", "2", "--wrt", "mu", "--times", "1000,5000", "--json", "-"},
                           dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = parse_json(r.out);
  EXPECT_EQ(j["wrt"], json::array({"mu"}));
  ASSERT_EQ(j["outputs"].size(), 2u);
  EXPECT_EQ(keys_of(j["outputs"][0]), (std::set<std::string>{"t", "xf", "stm", "stt", "dxf_dp", "d2xf_dz2"}));
  const Registry reg({plugin_dir});
  const auto d = reg.load_model("two_body");
  const auto b = reg.load_backend("hyperdual");
  Problem p;
  p.x0 = sens_test::seed_state();
  p.tf = 7000.0;
  p.order = 2;
  p.wrt = {"mu"};
  p.times = {1000.0, 5000.0};
  const Result res = sens::propagate(*d, *b, p);
  for (int i = 0; i < 6; ++i) {
    expect_vector_bits(j["dxf_dp"][i], {res.dxf_dp[i]}, fmt::format("dxf_dp[{}]", i));
    for (int k = 0; k < 7; ++k) {
      const auto first = res.d2xf_dz2.begin() + (i * 7 + k) * 7;
      expect_vector_bits(j["d2xf_dz2"][i][k], std::vector<double>(first, first + 7), "d2xf_dz2");
    }
  }
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(j["outputs"][k]["t"].get<double>(), p.times[k]);
    expect_vector_bits(j["outputs"][k]["xf"], res.outputs[k].xf, "outputs xf");
    for (int i = 0; i < 6; ++i)
      expect_vector_bits(
          j["outputs"][k]["stm"][i],
          std::vector<double>(res.outputs[k].stm.begin() + i * 6, res.outputs[k].stm.begin() + i * 6 + 6),
          "outputs stm");
  }
  // Names are checked against the model, times against [t0, tf].
  const CliRun bad =
      run_cli(propagate_two_body({"--elements", seed_elements, "--tof", "7000", "--wrt", "nu"}), dir.path());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("model 'two_body' has no parameter 'nu'; its parameters are: mu"), std::string::npos)
      << bad.err;
  const CliRun late =
      run_cli(propagate_two_body({"--elements", seed_elements, "--tof", "7000", "--times", "8000"}), dir.path());
  EXPECT_EQ(late.exit_code, 1);
  EXPECT_NE(late.err.find("output time 0 (8000) must lie between t0 = 0 and tf = 7000"), std::string::npos) << late.err;
}
