// The command line and untrusted plugins: shadowed and impostor
// plugins in `sens list`, text from plugins escaped, broken backends reported instead of crashing
// the host, the order hint, `validate` with a reference of the highest order and rows for
// backends that fail, --version, full-precision parameter defaults.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <sens/version.hpp>

#include "cli_test_support.hpp"

namespace {

using namespace sens;
using namespace sens::test;
using nlohmann::json;

const fs::path defective = bad_plugin_dir / "sens-backend-defective.so";

CliOptions plugin_path(const fs::path& dir) { return {{"SENS_PLUGIN_PATH=" + dir.string()}, {}}; }

std::vector<std::string> with_defect(const std::string& defect, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"propagate", "--model", "two_body", "--backend", defective.string(), "--state",
                                leo_state,   "--tof",   "60",       "--option",  "defect=" + defect};
  for (auto& e : extra) a.push_back(std::move(e));
  return a;
}

// ---- --version, list --------------------------------------------------------------------------

TEST(CliPlugins, Version) {
  TempDir dir;
  const CliRun r = run_cli({"--version"}, dir.path());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, fmt::format("sens {} (plugin ABI {})\n", SENS_VERSION_STRING, SENS_ABI_VERSION));
}

// The defaults were printed with {:g}: mu=398600 for 398600.4418.
TEST(CliPlugins, ListPrintsParameterDefaultsInFull) {
  TempDir dir;
  const CliRun r = run_cli({"list"}, dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(" mu=398600.4418 [km^3/s^2]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" j2=0.00108262668 [1]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" mu=0.01215058560962404 [1]"), std::string::npos) << r.out;
}

// A two_body earlier on the search path wins, and `list` says which one it shadows.
TEST(CliPlugins, ListShowsShadowedPluginsAndTheOneThatWins) {
  TempDir dir, plugins;
  fs::copy_file(model_plugin("two_body"), plugins / "sens-model-two_body.so");
  const CliRun r = run_cli({"list"}, dir.path(), plugin_path(plugins.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(fmt::format("  shadowed model   two_body           {} (the one used is {})\n",
                                   model_plugin("two_body").string(), (plugins / "sens-model-two_body.so").string())),
            std::string::npos)
      << r.out;
  const CliRun j = run_cli({"list", "--json"}, dir.path(), plugin_path(plugins.path()));
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const json out = parse_json(j.out);
  ASSERT_EQ(out["shadowed"].size(), 1u) << j.out;
  EXPECT_EQ(out["shadowed"][0], (json{{"kind", "model"},
                                      {"name", "two_body"},
                                      {"path", model_plugin("two_body").string()},
                                      {"shadowed_by", (plugins / "sens-model-two_body.so").string()}}));
  for (const auto& m : out["models"])
    if (m["name"] == "two_body") {
      EXPECT_EQ(m["path"], (plugins / "sens-model-two_body.so").string());
    }
}

// A file sens-model-aa_impostor.so whose entry says two_body hid the real two_body.
TEST(CliPlugins, AnImpostorCannotPoseAsAnotherPlugin) {
  TempDir dir, plugins;
  const fs::path impostor = plugins / "sens-model-aa_impostor.so";
  fs::copy_file(model_plugin("two_body"), impostor);
  const CliRun r = run_cli({"list", "--json"}, dir.path(), plugin_path(plugins.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json out = parse_json(r.out);
  int two_body = 0;
  for (const auto& m : out["models"]) {
    if (m["name"] != "two_body") continue;
    ++two_body;
    EXPECT_EQ(m["path"], model_plugin("two_body").string());
  }
  EXPECT_EQ(two_body, 1);
  ASSERT_EQ(out["problems"].size(), 1u) << r.out;
  EXPECT_EQ(out["problems"][0]["reason"],
            fmt::format("plugin '{}' declares the model 'two_body', but its file name says otherwise; a model plugin "
                        "named 'two_body' must be in a file named sens-model-two_body.so",
                        impostor.string()));
  const CliRun load = run_cli(
      {"propagate", "--model", impostor.string(), "--backend", "variational", "--state", leo_state, "--tof", "60"},
      dir.path());
  EXPECT_EQ(load.exit_code, 1);
  EXPECT_NE(load.err.find("declares the model 'two_body', but its file name says otherwise"), std::string::npos)
      << load.err;
}

// Descriptions, units and names from plugins were printed raw (a newline broke the
// listing, escape sequences reached the terminal).
TEST(CliPlugins, TextFromPluginsIsEscaped) {
  TempDir dir, plugins;
  for (const char* bad : {"escapes", "badname"})
    fs::copy_file(bad_plugin(bad), plugins / fmt::format("sens-model-{}.so", bad));
  const CliRun r = run_cli({"list"}, dir.path(), plugin_path(plugins.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (char c : r.out) EXPECT_TRUE(c == '\n' || static_cast<unsigned char>(c) >= 0x20) << int(c) << " in " << r.out;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos);
  EXPECT_NE(r.out.find("  model    escapes            n=1 m=0 k=0.1 [1/s\\x1b]0;title\\x07]  -- line one\\nline "
                       "two\\r\\x1b[31mred\\x1b[0m \\xc2\\x9b2J\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(fmt::format("  problem  {}: plugin '{}' declares the name \"bad\\nname\\x1b[2J\", which is not "
                                   "a plugin name (letters, digits, '_' and '-', at most 64)\n",
                                   (plugins / "sens-model-badname.so").string(),
                                   (plugins / "sens-model-badname.so").string())),
            std::string::npos)
      << r.out;
  // In JSON the same texts are JSON strings, escaped by the JSON rules.
  const CliRun j = run_cli({"list", "--json"}, dir.path(), plugin_path(plugins.path()));
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(j.out.find('\x1b'), std::string::npos);
  // (The document is held in a variable: a range-for over a member of the temporary that
  // parse_json returns would read it after its destruction, which ASan caught.)
  const auto doc = parse_json(j.out);
  bool found = false;
  for (const auto& m : doc["models"]) {
    if (m["name"] == "escapes") {
      found = true;
      EXPECT_EQ(m["description"],
                "line one\nline two\r\x1b[31mred\x1b[0m \xc2\x9b"
                "2J");
    }
  }
  EXPECT_TRUE(found) << j.out;
}

// The host did not terminate the plugin's 1024-byte error buffer.
TEST(CliPlugins, AFullErrorBufferIsTerminated) {
  TempDir dir;
  const CliRun r = run_cli({"propagate", "--model", bad_plugin("fillsbuffer").string(), "--backend", "variational",
                            "--state", "1", "--tof", "1"},
                           dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "sens: error: plugin 'fillsbuffer' failed to create its model: " + std::string(1023, 'A') + "\n");
}

// Models with a state of 0 or -1 components were listed as valid.
TEST(CliPlugins, ImpossibleDimensionsAreRefusedAtLoad) {
  TempDir dir, plugins;
  for (const char* bad : {"nostate", "negstate"})
    fs::copy_file(bad_plugin(bad), plugins / fmt::format("sens-model-{}.so", bad));
  const CliRun r = run_cli({"list", "--json"}, dir.path(), plugin_path(plugins.path()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json out = parse_json(r.out);
  for (const auto& m : out["models"]) EXPECT_NE(m["name"], "nostate") << m.dump();
  std::set<std::string> reasons;
  for (const auto& p : out["problems"]) reasons.insert(p["reason"].get<std::string>());
  for (const auto& [name, dim] : {std::pair<std::string, int>{"nostate", 0}, {"negstate", -1}}) {
    EXPECT_EQ(reasons.count(fmt::format("model plugin '{}' declares {} state components and 0 controls; a model needs "
                                        "at least one state component and no negative number of controls",
                                        (plugins / ("sens-model-" + name + ".so")).string(), dim)),
              1u)
        << r.out;
  }
}

// A plugin folder that cannot be read was skipped silently.
TEST(CliPlugins, AnUnreadableFolderIsReported) {
  TempDir dir, plugins;
  const fs::path locked = plugins / "locked";
  fs::create_directory(locked);
  fs::copy_file(model_plugin("two_body"), locked / "sens-model-two_body.so");
  chmod(locked.c_str(), 0);
  chmod(plugins.path().c_str(), 0755);
  chmod(dir.path().c_str(), 0777);
  std::vector<std::string> args = {"list", "--json"};
  CliOptions options = plugin_path(locked);
  CliRun r;
  if (geteuid() == 0) {  // root reads anything: run as nobody
    if (std::system("setpriv --help >/dev/null 2>&1") != 0) GTEST_SKIP() << "running as root without setpriv";
    std::string cmd = "cd ";  // appends only (see run_cli)
    cmd += shell_quote(dir.path().string());
    cmd += " && SENS_PLUGIN_PATH=";
    cmd += shell_quote(locked.string());
    cmd += " setpriv --reuid=65534 --regid=65534 --clear-groups ";
    cmd += shell_quote(SENS_TEST_CLI);
    cmd += " list --json > ";
    cmd += shell_quote((dir / "out").string());
    cmd += " 2>&1";
    r.exit_code = WEXITSTATUS(std::system(cmd.c_str()));
    r.out = read_file(dir / "out");
  } else {
    r = run_cli(args, dir.path(), options);
  }
  chmod(locked.c_str(), 0755);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json out = parse_json(r.out);
  ASSERT_EQ(out["problems"].size(), 1u) << r.out;
  EXPECT_EQ(out["problems"][0]["path"], locked.string());
  EXPECT_EQ(out["problems"][0]["reason"], "cannot read the plugin folder: Permission denied");
}

// ---- backends that misbehave --------------------------------------------------------------------

// Result sizes that disagree with the dimension crashed the host.
TEST(CliPlugins, ABackendReturningTheWrongSizesIsAnError) {
  TempDir dir;
  const CliRun r = run_cli(with_defect("short_xf", {"--json", "out.json"}), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "sens: error: backend 'defective' returned 5 values of xf for model 'two_body' at order 1, but 6 were "
            "expected (6); the backend is broken\n");
  EXPECT_TRUE(dir.entries().empty());
}

// An exception that is not a std::exception aborted the host.
TEST(CliPlugins, ABackendThrowingANonStdExceptionIsAnError) {
  TempDir dir;
  const CliRun r = run_cli(with_defect("throw_int"), dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "sens: error: backend 'defective' threw something that is not an exception\n");
}

// The "backends that compute order N" hint was added to unrelated errors.
TEST(CliPlugins, TheOrderHintIsOnlyForAnUnsupportedOrder) {
  TempDir dir;
  const CliRun other = run_cli(with_defect("unsupported"), dir.path());
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_EQ(other.err, "sens: error: backend 'defective' does not support this model's layout\n");
  const CliRun order = run_cli(with_defect("none", {"--order", "2"}), dir.path());
  EXPECT_EQ(order.exit_code, 1);
  EXPECT_EQ(order.err.rfind("sens: error: backend 'defective' does not compute order 2; it supports order 0, 1; "
                            "backends that compute order 2: ",
                            0),
            0u)
      << order.err;
  EXPECT_NE(order.err.find("variational"), std::string::npos) << order.err;
}

// Building the hint loads every backend; broken ones are left out of it.
TEST(CliPlugins, TheOrderHintSurvivesBrokenBackends) {
  TempDir dir, plugins;
  write_file(plugins / "sens-backend-text.so", "not a library\n");
  fs::copy_file(bad_plugin("abi999"), plugins / "sens-backend-abi999.so");
  fs::copy_file(bad_plugin("createfails"), plugins / "sens-backend-createfails.so");
  fs::copy_file(bad_plugin_dir / "sens-backend-skewed.so", plugins / "sens-backend-skewed.so");
  const CliRun r = run_cli(
      {"propagate", "--model", "two_body", "--backend", "dual", "--order", "2", "--state", leo_state, "--tof", "60"},
      dir.path(), plugin_path(plugins.path()));
  EXPECT_EQ(r.exit_code, 1);
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("sens: error: backend 'dual' does not compute order 2; it supports order 1; backends that "
                           "compute order 2: ",
                           0),
            0u)
      << r.err;
  EXPECT_NE(lines[0].find("skewed"), std::string::npos) << r.err;
  EXPECT_NE(lines[0].find("variational"), std::string::npos) << r.err;
}

// ---- validate ------------------------------------------------------------------------------------

// The reference was the first backend, whatever its order: `dual,variational --order 2`
// compared variational's STT with nothing.
TEST(CliPlugins, TheReferenceIsTheFirstBackendOfTheHighestOrder) {
  TempDir dir;
  const CliRun r = run_cli({"validate", "--model", "two_body", "--backends", "dual,variational,hyperdual", "--order",
                            "2", "--state", leo_state, "--tof", "600", "--json", "cmp.json"},
                           dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 7u) << r.out;
  EXPECT_EQ(lines[0].rfind("model two_body  order 2  reference variational  tolerance 1e-12", 0), 0u) << r.out;
  EXPECT_NE(lines[2].find("compared"), std::string::npos) << lines[2];
  EXPECT_EQ(lines[3].rfind("dual ", 0), 0u) << lines[3];
  EXPECT_NE(lines[3].find("  xf,stm "), std::string::npos) << lines[3];
  EXPECT_NE(lines[3].find(" ok"), std::string::npos) << lines[3];
  EXPECT_NE(lines[4].find("reference"), std::string::npos) << lines[4];
  EXPECT_NE(lines[5].find("  xf,stm,stt "), std::string::npos) << lines[5];
  const json j = parse_json(read_file(dir / "cmp.json"));
  EXPECT_EQ(j["reference"], "variational");
  EXPECT_EQ(j["backends"][0]["compared"], json::array({"xf", "stm"}));
  EXPECT_EQ(j["backends"][1]["status"], "reference");
  EXPECT_EQ(j["backends"][2]["compared"], json::array({"xf", "stm", "stt"}));
  EXPECT_LT(j["backends"][2]["stt"].get<double>(), 1e-14);
}

// `validate --backends all` stopped at the first backend that threw; now that row says why and
// the others run.
TEST(CliPlugins, ValidateAllSurvivesAThrowingBackend) {
  TempDir dir, plugins;
  fs::copy_file(defective, plugins / "sens-backend-defective.so");
  const CliRun r = run_cli({"validate", "--model", "two_body", "--backends", "all", "--option", "defect=throw_std",
                            "--state", leo_state, "--tof", "600", "--json", "cmp.json"},
                           dir.path(), plugin_path(plugins.path()));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("failed: backend 'defective' failed: the defective backend threw on purpose\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("some backends did not run (see their status)\n"), std::string::npos) << r.out;
  const json j = parse_json(read_file(dir / "cmp.json"));
  EXPECT_EQ(j["reference"], "variational");
  EXPECT_EQ(j["pass"], false);
  int ran = 0;
  for (const auto& row : j["backends"]) {
    if (row["backend"] == "defective") {
      EXPECT_EQ(row["status"], "failed");
      EXPECT_EQ(row["message"], "backend 'defective' failed: the defective backend threw on purpose");
    } else if (row["status"] == "ok" || row["status"] == "reference") {
      ++ran;
    }
  }
  EXPECT_GE(ran, 4) << j.dump(1);
}

// An exact backend that returns no dxf/du for a model with controls was shown "-" and passed.
TEST(CliPlugins, ValidateDoesNotPassAMissingDxfDu) {
  TempDir dir;
  const CliRun r =
      run_cli({"validate", "--model", "orbit_raising", "--backends", "variational," + defective.string(), "--option",
               "defect=no_dxf_du", "--state", "1,0,0,1", "--control", "0.1", "--tof", "1", "--json", "cmp.json"},
              dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  const json j = parse_json(read_file(dir / "cmp.json"));
  ASSERT_EQ(j["backends"].size(), 2u);
  EXPECT_EQ(j["backends"][0]["compared"], json::array({"xf", "stm", "dxf_du"}));
  EXPECT_EQ(j["backends"][1]["status"], "failed");
  EXPECT_EQ(j["backends"][1]["message"],
            "backend 'defective' returned 0 values of dxf_du for model 'orbit_raising' at order 1, but 4 were expected "
            "(4 x 1); the backend is broken");
}

}  // namespace
