// A plugin is untrusted code and data, at the registry and the engine: its
// file name must say what its entry says, its name must be a plugin name, its error buffer is
// terminated by the host, impossible dimensions are refused, shadowed plugins and unreadable
// folders are reported, and the engine turns its wrong sizes and foreign exceptions into errors.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <sens/engine.hpp>
#include <sens/plugin/registry.hpp>

#include "engine_test_support.hpp"

namespace {

using namespace sens;
using namespace sens::test;

TEST(PluginTrust, TheFileNameMustBeWhatTheEntrySays) {
  TempDir dir;
  const fs::path impostor = dir / "sens-model-aa_impostor.so";
  fs::copy_file(model_plugin("two_body"), impostor);
  expect_error([&] { (void)inspect_plugin(impostor); }, ErrorKind::plugin,
               fmt::format("plugin '{}' declares the model 'two_body', but its file name says otherwise; a model "
                           "plugin named 'two_body' must be in a file named sens-model-two_body.so",
                           impostor.string()));
  const fs::path wrong_kind = dir / "sens-backend-two_body.so";
  fs::copy_file(model_plugin("two_body"), wrong_kind);
  expect_error([&] { (void)Registry({dir.path()}).load_backend("two_body"); }, ErrorKind::plugin,
               fmt::format("plugin '{}' declares the model 'two_body', but its file name says otherwise; a model "
                           "plugin named 'two_body' must be in a file named sens-model-two_body.so",
                           wrong_kind.string()));
  // The impostor does not hide the real two_body, which comes later on the path.
  const PluginScan scan = Registry({dir.path(), plugin_dir}).scan();
  for (const auto& p : scan.plugins)
    if (p.name == "two_body") {
      EXPECT_EQ(p.path, model_plugin("two_body"));
    }
  EXPECT_EQ(scan.problems.size(), 2u);
  EXPECT_TRUE(scan.shadowed.empty());
}

TEST(PluginTrust, ScanListsShadowedPluginsWithTheOneThatWins) {
  TempDir dir;
  fs::copy_file(model_plugin("two_body"), dir / "sens-model-two_body.so");
  fs::copy_file(backend_plugin("dual"), dir / "sens-backend-dual.so");
  const PluginScan scan = Registry({dir.path(), plugin_dir}).scan();
  ASSERT_EQ(scan.shadowed.size(), 2u);
  for (const auto& s : scan.shadowed) {
    EXPECT_EQ(s.path.parent_path(), plugin_dir);
    EXPECT_EQ(s.shadowed_by, dir / s.path.filename());
  }
  for (const auto& p : scan.plugins) EXPECT_TRUE(p.shadowed_by.empty());
  EXPECT_TRUE(scan.problems.empty());
  // discover() is the winners.
  EXPECT_EQ(Registry({dir.path(), plugin_dir}).discover().size(), scan.plugins.size());
}

TEST(PluginTrust, ANameMustBeAPluginName) {
  const auto p = bad_plugin("badname");
  expect_error([&] { (void)inspect_plugin(p); }, ErrorKind::plugin,
               fmt::format("plugin '{}' declares the name \"bad\\nname\\x1b[2J\", which is not a plugin name "
                           "(letters, digits, '_' and '-', at most 64)",
                           p.string()));
}

TEST(PluginTrust, TheHostTerminatesTheErrorBuffer) {
  expect_error([&] { (void)Registry(std::vector<fs::path>{}).load_model(bad_plugin("fillsbuffer").string()); },
               ErrorKind::plugin, "plugin 'fillsbuffer' failed to create its model: " + std::string(1023, 'A'));
}

TEST(PluginTrust, ImpossibleDimensionsAreRefusedAtLoad) {
  for (const auto& [name, dim] : {std::pair<std::string, int>{"nostate", 0}, {"negstate", -1}}) {
    expect_error(
        [&] { (void)Registry(std::vector<fs::path>{}).load_model(bad_plugin(name).string()); }, ErrorKind::plugin,
        fmt::format("model plugin '{}' declares {} state components and 0 controls; a model needs at least one "
                    "state component and no negative number of controls",
                    bad_plugin(name).string(), dim));
  }
}

TEST(PluginTrust, FoldersThatCannotBeReadAreReported) {
  TempDir dir;
  write_file(dir / "file", "x");
  const PluginScan scan = Registry({dir / "file", dir / "missing"}).scan();
  ASSERT_EQ(scan.problems.size(), 1u);  // a missing folder is not a problem
  EXPECT_EQ(scan.problems[0].path, dir / "file");
  EXPECT_EQ(scan.problems[0].reason, "is on the plugin search path but is not a folder");

  // A folder without read permission, seen by a process that permissions apply to.
  const fs::path locked = dir / "locked";
  fs::create_directory(locked);
  chmod(dir.path().c_str(), 0755);
  chmod(locked.c_str(), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(3);
    const PluginScan s = Registry({locked}).scan();
    const bool ok = s.problems.size() == 1 && s.problems[0].path == locked &&
                    s.problems[0].reason == "cannot read the plugin folder: Permission denied";
    _exit(ok ? 0 : 1);
  }
  const int status = wait_exit_status(pid);
  chmod(locked.c_str(), 0755);
  if (status == 3) GTEST_SKIP() << "cannot drop root privileges here";
  EXPECT_EQ(status, 0);
}

// The engine's defences, with a real broken plugin: sizes that disagree with the dimension, and
// exceptions that are not std::exceptions.
TEST(PluginTrust, TheEngineReportsABrokenBackend) {
  const Registry reg({plugin_dir});
  const auto d = reg.load_model("two_body");
  const auto b = reg.load_backend((bad_plugin_dir / "sens-backend-defective.so").string());
  Problem p;
  p.x0 = {7000, 0, 0, 0, 7.5, 1};
  p.tf = 60;
  p.options["defect"] = "short_xf";
  expect_error([&] { (void)propagate(*d, *b, p); }, ErrorKind::plugin,
               "backend 'defective' returned 5 values of xf for model 'two_body' at order 1, but 6 were expected (6); "
               "the backend is broken");
  p.options["defect"] = "throw_int";
  expect_error([&] { (void)propagate(*d, *b, p); }, ErrorKind::plugin,
               "backend 'defective' threw something that is not an exception");
  p.options["defect"] = "nan_stm";
  // A non-finite entry is a numerical failure: a status naming the entry, the arrays cleared.
  const Result r = propagate(*d, *b, p);
  EXPECT_EQ(r.status, IntegrationStatus::non_finite);
  EXPECT_EQ(r.message, "defective: the propagation from t = 0 to tf = 60 gave a non-finite stm entry [0][1] = nan");
  EXPECT_TRUE(r.stm.empty());
  expect_error([&] { r.throw_if_failed(); }, ErrorKind::integration, r.message);
}

}  // namespace
