// Plugin loading through sens::Registry: by name, by path, through SENS_PLUGIN_PATH, the search
// order, object lifetime, discovery, and every error path with its exact message.
#include <dlfcn.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sens/engine.hpp>
#include <sens/plugin/registry.hpp>
#include <set>

#include "engine_test_support.hpp"

namespace {

using namespace sens;
using namespace sens::test;

constexpr double mu_earth = 398600.4418;

Registry build_registry() { return Registry({plugin_dir}); }

// A circular equatorial orbit of radius r, propagated a quarter period through whatever model and
// backend were loaded: it must end at (0, r, 0) with velocity (-v, 0, 0).
void expect_quarter_orbit(const Dynamics& d, const SensitivityBackend& b) {
  const double r = 7000.0, v = std::sqrt(mu_earth / r);
  const double period = 2.0 * std::numbers::pi * std::sqrt(r * r * r / mu_earth);
  Problem p;
  p.x0 = {r, 0, 0, 0, v, 0};
  p.tf = period / 4.0;
  p.order = 1;
  const Result res = sens::propagate(d, b, p);
  ASSERT_EQ(res.xf.size(), 6u);
  EXPECT_NEAR(res.xf[0], 0.0, 1e-8 * r);
  EXPECT_NEAR(res.xf[1], r, 1e-8 * r);
  EXPECT_NEAR(res.xf[3], -v, 1e-8 * v);
  EXPECT_NEAR(res.xf[4], 0.0, 1e-8 * v);
  EXPECT_EQ(res.stm.size(), 36u);
  EXPECT_GT(res.steps, 0);
}

bool library_is_loaded(const fs::path& path) {
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (!h) return false;
  dlclose(h);  // drop the reference RTLD_NOLOAD just took
  return true;
}

// ---- success paths ------------------------------------------------------------------------------

TEST(PluginLoading, LoadsModelAndBackendByName) {
  const Registry reg = build_registry();
  const auto d = reg.load_model("two_body");
  const auto b = reg.load_backend("variational");
  ASSERT_TRUE(d);
  ASSERT_TRUE(b);
  EXPECT_EQ(d->name(), "two_body");
  EXPECT_EQ(d->state_dim(), 6);
  EXPECT_EQ(d->control_dim(), 0);
  ASSERT_EQ(d->parameter_specs().size(), 1u);
  EXPECT_STREQ(d->parameter_specs()[0].name, "mu");
  EXPECT_EQ(d->parameter_specs()[0].default_value, mu_earth);
  EXPECT_EQ(b->name(), "variational");
  EXPECT_EQ(b->orders(), (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(b->exact());
  expect_quarter_orbit(*d, *b);
}

TEST(PluginLoading, ResolvesNamesInTheBuildTree) {
  const Registry reg = build_registry();
  EXPECT_EQ(reg.resolve(PluginKind::model, "two_body"), model_plugin("two_body"));
  EXPECT_EQ(reg.resolve(PluginKind::backend, "variational"), backend_plugin("variational"));
}

TEST(PluginLoading, LoadsByPath) {
  // An empty search path: only the paths themselves can work.
  const Registry reg(std::vector<fs::path>{});
  const auto d = reg.load_model(model_plugin("two_body").string());
  const auto b = reg.load_backend(backend_plugin("variational").string());
  EXPECT_EQ(d->name(), "two_body");
  EXPECT_EQ(b->name(), "variational");
  EXPECT_EQ(reg.resolve(PluginKind::model, model_plugin("two_body").string()), model_plugin("two_body"));
  expect_quarter_orbit(*d, *b);
}

TEST(PluginLoading, InspectReadsTheEntryWithoutCreating) {
  const PluginInfo info = inspect_plugin(model_plugin("two_body"));
  EXPECT_EQ(info.name, "two_body");
  EXPECT_EQ(info.kind, PluginKind::model);
  EXPECT_EQ(info.path, model_plugin("two_body"));
  EXPECT_FALSE(info.description.empty());
  EXPECT_NE(info.build_info.find("sens "), std::string::npos) << info.build_info;
  const PluginInfo binfo = inspect_plugin(backend_plugin("variational"));
  EXPECT_EQ(binfo.name, "variational");
  EXPECT_EQ(binfo.kind, PluginKind::backend);
}

TEST(PluginLoading, DefaultSearchPathStartsWithSensPluginPathThenTheBuildTree) {
  TempDir a, b;
  const ScopedEnv env("SENS_PLUGIN_PATH", a.path().string() + "::" + b.path().string() + ":");
  const Registry reg;
  const auto& sp = reg.search_path();
  ASSERT_GE(sp.size(), 3u);
  EXPECT_EQ(sp[0], a.path());
  EXPECT_EQ(sp[1], b.path());  // the empty entries are skipped
  EXPECT_EQ(sp[2], plugin_dir);
}

TEST(PluginLoading, DefaultSearchPathWithoutSensPluginPathIsTheBuildTreeFirst) {
  const ScopedEnv env("SENS_PLUGIN_PATH", std::nullopt);
  const Registry reg;
  ASSERT_FALSE(reg.search_path().empty());
  EXPECT_EQ(reg.search_path().front(), plugin_dir);
  EXPECT_EQ(reg.load_model("two_body")->name(), "two_body");
}

TEST(PluginLoading, FindsPluginsThroughSensPluginPath) {
  TempDir dir;
  // A copy of the model and a symbolic link to the backend.
  fs::copy_file(model_plugin("two_body"), dir / "sens-model-two_body.so");
  fs::create_symlink(backend_plugin("variational"), dir / "sens-backend-variational.so");
  const ScopedEnv env("SENS_PLUGIN_PATH", dir.path().string());
  const Registry reg;
  EXPECT_EQ(reg.resolve(PluginKind::model, "two_body"), dir / "sens-model-two_body.so");
  EXPECT_EQ(reg.resolve(PluginKind::backend, "variational"), dir / "sens-backend-variational.so");
  const auto d = reg.load_model("two_body");
  const auto b = reg.load_backend("variational");
  expect_quarter_orbit(*d, *b);
  // The copy is what got loaded.
  EXPECT_TRUE(library_is_loaded(dir / "sens-model-two_body.so"));
}

TEST(PluginLoading, SensPluginPathShadowsTheBuildTree) {
  TempDir dir;
  // A file named two_body in SENS_PLUGIN_PATH that is really the plugin `createfails`: it is found
  // first (if the build tree's two_body were, the load would succeed) and refused, since its entry
  // is not what its name says.
  fs::copy_file(bad_plugin("createfails"), dir / "sens-model-two_body.so");
  const ScopedEnv env("SENS_PLUGIN_PATH", dir.path().string());
  const Registry reg;
  expect_error([&] { (void)reg.load_model("two_body"); }, ErrorKind::plugin,
               fmt::format("plugin '{}' declares the model 'createfails', but its file name says otherwise; a model "
                           "plugin named 'createfails' must be in a file named sens-model-createfails.so",
                           (dir / "sens-model-two_body.so").string()));
  // discover(): the first plugin of each kind and name wins, and its path is the shadowing one.
  TempDir good;
  fs::copy_file(model_plugin("two_body"), good / "sens-model-two_body.so");
  const Registry reg2({good.path(), plugin_dir});
  const auto infos = reg2.discover();
  const auto n = std::count_if(infos.begin(), infos.end(), [](const PluginInfo& i) { return i.name == "two_body"; });
  EXPECT_EQ(n, 1);
  for (const auto& i : infos)
    if (i.name == "two_body") {
      EXPECT_EQ(i.path, good / "sens-model-two_body.so");
    }
  EXPECT_EQ(reg2.resolve(PluginKind::model, "two_body"), good / "sens-model-two_body.so");
}

TEST(PluginLoading, ObjectsKeepTheirLibraryAlive) {
  std::shared_ptr<Dynamics> d;
  std::shared_ptr<SensitivityBackend> b;
  {
    const Registry reg = build_registry();
    d = reg.load_model("two_body");
    b = reg.load_backend("variational");
  }  // the registry is gone; the objects alone hold their libraries
  EXPECT_TRUE(library_is_loaded(model_plugin("two_body")));
  EXPECT_TRUE(library_is_loaded(backend_plugin("variational")));
  double x[6] = {7000, 0, 0, 0, 7.5, 0}, f[6] = {};
  const double mu[] = {mu_earth};
  d->rhs(0.0, x, nullptr, mu, f);
  EXPECT_DOUBLE_EQ(f[3], -mu_earth / (7000.0 * 7000.0));
  expect_quarter_orbit(*d, *b);

  // Two objects from the same file: destroying one leaves the other usable.
  auto d2 = build_registry().load_model("two_body");
  d.reset();
  d2->rhs(0.0, x, nullptr, mu, f);
  EXPECT_DOUBLE_EQ(f[3], -mu_earth / (7000.0 * 7000.0));
  EXPECT_TRUE(library_is_loaded(model_plugin("two_body")));
}

TEST(PluginLoading, TheLibraryIsUnloadedAfterItsLastObject) {
  // The test model `decay` is built without STB_GNU_UNIQUE symbols, which would pin it in memory.
  const fs::path path = bad_plugin("decay");
  ASSERT_FALSE(library_is_loaded(path));
  std::shared_ptr<Dynamics> d;
  {
    const Registry reg(std::vector<fs::path>{});
    d = reg.load_model(path.string());
    EXPECT_TRUE(library_is_loaded(path));
    auto d2 = reg.load_model(path.string());
    EXPECT_EQ(d2->name(), "decay");
  }  // the registry and the second object are gone
  EXPECT_TRUE(library_is_loaded(path));
  const double x = 2.0;
  double f = 0.0;
  const std::vector<double> k = default_parameters(*d);
  d->rhs(0.0, &x, nullptr, k.data(), &f);
  EXPECT_EQ(f, -1.0);  // -k x with k = 0.5
  d.reset();
  EXPECT_FALSE(library_is_loaded(path));
  // inspect_plugin() loads and unloads: nothing stays behind.
  EXPECT_EQ(inspect_plugin(path).name, "decay");
  EXPECT_FALSE(library_is_loaded(path));
}

TEST(PluginLoading, AnErrorThrownInsideAPluginIsASensErrorInTheHost) {
  const Registry reg = build_registry();
  const auto d = reg.load_model("two_body");
  const auto b = reg.load_backend("variational");
  Problem p;
  p.x0 = {7000, 0, 0, 0, 7.5, 0};
  p.tf = 10;
  p.options["bogus"] = "1";
  // Thrown by the backend's code in the plugin, caught here by type.
  expect_error([&] { (void)propagate(*d, *b, p); }, ErrorKind::not_found,
               "backend 'variational' has no option 'bogus'; its options are: rhs");
  // A parameter name is checked against the model's own list.
  expect_error([&] { set_parameter(p, *d, "nu", 1.0); }, ErrorKind::not_found,
               "model 'two_body' has no parameter 'nu'; its parameters are: mu");
}

TEST(PluginDiscovery, ListsEveryBuiltPlugin) {
  std::vector<PluginProblem> problems;
  const auto infos = build_registry().discover(&problems);
  EXPECT_TRUE(problems.empty()) << (problems.empty() ? "" : problems[0].path.string() + ": " + problems[0].reason);
  std::set<fs::path> listed;
  for (const auto& i : infos) listed.insert(i.path);
  // Every plugin file the build produced is listed, and nothing else.
  std::set<fs::path> built;
  for (const auto& e : fs::directory_iterator(plugin_dir)) {
    const auto name = e.path().filename().string();
    if (name.rfind("sens-", 0) == 0 && e.path().extension() == ".so") built.insert(e.path());
  }
  EXPECT_EQ(listed, built);
  auto has = [&](PluginKind k, const std::string& name) {
    return std::any_of(infos.begin(), infos.end(), [&](const PluginInfo& i) { return i.kind == k && i.name == name; });
  };
  EXPECT_TRUE(has(PluginKind::model, "two_body"));
  EXPECT_TRUE(has(PluginKind::backend, "variational"));
  EXPECT_FALSE(has(PluginKind::backend, "two_body"));
}

TEST(PluginDiscovery, ReportsBrokenFilesInsteadOfThrowing) {
  TempDir dir;
  for (const char* bad : {"abi999", "noentry", "createfails", "badkind"}) {
    fs::copy_file(bad_plugin(bad), dir / fmt::format("sens-model-{}.so", bad));
  }
  write_file(dir / "sens-model-text.so", std::string(200, 'x') + "\nthis is not a shared library\n");
  write_file(dir / "README.txt", "not named like a plugin: ignored\n");
  fs::copy_file(model_plugin("two_body"), dir / "sens-model-two_body.so");
  std::vector<PluginProblem> problems;
  const Registry reg({dir.path(), dir / "does-not-exist"});
  std::vector<PluginInfo> infos;
  ASSERT_NO_THROW(infos = reg.discover(&problems));
  // createfails has a valid entry: discovery does not create objects, so it is listed.
  std::set<std::string> names;
  for (const auto& i : infos) names.insert(i.name);
  EXPECT_EQ(names, (std::set<std::string>{"createfails", "two_body"}));
  std::set<std::string> broken;
  for (const auto& p : problems) {
    broken.insert(p.path.filename().string());
    EXPECT_NE(p.reason.find(p.path.string()), std::string::npos) << p.reason;  // each reason names its file
  }
  EXPECT_EQ(broken, (std::set<std::string>{"sens-model-abi999.so", "sens-model-badkind.so", "sens-model-noentry.so",
                                           "sens-model-text.so"}));
  // Without a problems vector it still does not throw.
  EXPECT_NO_THROW((void)reg.discover());
}

// ---- error paths --------------------------------------------------------------------------------

TEST(PluginErrors, MissingFile) {
  const Registry reg = build_registry();
  expect_error([&] { (void)reg.load_model("/nonexistent/sens-model-x.so"); }, ErrorKind::plugin,
               "plugin file '/nonexistent/sens-model-x.so' does not exist");
  expect_error([&] { (void)reg.load_backend("/nonexistent/sens-backend-x.so"); }, ErrorKind::plugin,
               "plugin file '/nonexistent/sens-backend-x.so' does not exist");
  expect_error([&] { (void)inspect_plugin("/nonexistent/sens-model-x.so"); }, ErrorKind::plugin,
               "plugin file '/nonexistent/sens-model-x.so' does not exist");
}

TEST(PluginErrors, NotARegularFile) {
  TempDir dir;
  fs::create_directory(dir / "sens-model-dir.so");
  const auto p = (dir / "sens-model-dir.so").string();
  expect_error([&] { (void)build_registry().load_model(p); }, ErrorKind::plugin,
               fmt::format("plugin path '{}' is not a regular file", p));
}

TEST(PluginErrors, NotASharedLibrary) {
  TempDir dir;
  const auto p = (dir / "sens-model-x.so").string();
  write_file(p, "This is a text file named like a plugin. " + std::string(100, '-') + "\n");
  // The reason comes from the dynamic loader (dlerror), which names the defect.
  expect_error([&] { (void)build_registry().load_model(p); }, ErrorKind::plugin,
               fmt::format("'{}' is not a loadable shared library: {}: invalid ELF header", p, p));
  expect_error([&] { (void)inspect_plugin(p); }, ErrorKind::plugin,
               fmt::format("'{}' is not a loadable shared library: {}: invalid ELF header", p, p));
  // An empty file.
  const auto e = (dir / "sens-model-empty.so").string();
  write_file(e, "");
  expect_error([&] { (void)build_registry().load_model(e); }, ErrorKind::plugin,
               fmt::format("'{}' is not a loadable shared library: {}: file too short", e, e));
}

TEST(PluginErrors, SharedLibraryWithoutTheEntrySymbol) {
  const auto p = bad_plugin("noentry").string();
  expect_error(
      [&] { (void)build_registry().load_model(p); }, ErrorKind::plugin,
      fmt::format("'{}' is a shared library but not a sens plugin (it exports no 'sens_plugin_entry' symbol)", p));
}

TEST(PluginErrors, AnotherAbiVersion) {
  const auto p = bad_plugin("abi999").string();
  expect_error([&] { (void)build_registry().load_model(p); }, ErrorKind::plugin,
               fmt::format("plugin '{}' was built for sens plugin ABI version 999, but this sens uses version {}; "
                           "rebuild the plugin",
                           p, SENS_ABI_VERSION));
  // An entry of another version whose symbol is only the version field: nothing beyond it may be
  // read (AddressSanitizer would report the overread).
  const auto q = bad_plugin("abi_next_short").string();
  expect_error([&] { (void)inspect_plugin(q); }, ErrorKind::plugin,
               fmt::format("plugin '{}' was built for sens plugin ABI version {}, but this sens uses version {}; "
                           "rebuild the plugin",
                           q, SENS_ABI_VERSION + 1, SENS_ABI_VERSION));
}

TEST(PluginErrors, UnknownKindAndIncompleteEntry) {
  const auto k = bad_plugin("badkind").string();
  expect_error([&] { (void)build_registry().load_model(k); }, ErrorKind::plugin,
               fmt::format("plugin '{}' declares an unknown kind 7 (expected 1 = model or 2 = backend)", k));
  const auto i = bad_plugin("incomplete").string();
  expect_error([&] { (void)build_registry().load_model(i); }, ErrorKind::plugin,
               fmt::format("plugin '{}' has an incomplete entry (name, create or destroy missing)", i));
}

TEST(PluginErrors, CreateFails) {
  const auto p = bad_plugin("createfails").string();
  expect_error([&] { (void)build_registry().load_model(p); }, ErrorKind::plugin,
               "plugin 'createfails' failed to create its model: the model's data file could not be opened");
}

TEST(PluginErrors, WrongKind) {
  const auto m = model_plugin("two_body").string();
  expect_error([&] { (void)build_registry().load_backend(m); }, ErrorKind::plugin,
               fmt::format("'{}' is a model plugin ('two_body'), but a backend was expected", m));
  const auto b = backend_plugin("variational").string();
  expect_error([&] { (void)build_registry().load_model(b); }, ErrorKind::plugin,
               fmt::format("'{}' is a backend plugin ('variational'), but a model was expected", b));
}

TEST(PluginErrors, UnknownNameListsWhatIsAvailable) {
  TempDir dir;
  fs::copy_file(model_plugin("two_body"), dir / "sens-model-two_body.so");
  fs::copy_file(backend_plugin("variational"), dir / "sens-backend-variational.so");
  const Registry reg({dir.path()});
  expect_error([&] { (void)reg.load_model("nope"); }, ErrorKind::not_found,
               fmt::format("unknown model 'nope'; available: two_body (searched {})", dir.path().string()));
  expect_error([&] { (void)reg.load_backend("nope"); }, ErrorKind::not_found,
               fmt::format("unknown backend 'nope'; available: variational (searched {})", dir.path().string()));
  // A backend name asked for as a model is unknown as a model.
  expect_error([&] { (void)reg.load_model("variational"); }, ErrorKind::not_found,
               fmt::format("unknown model 'variational'; available: two_body (searched {})", dir.path().string()));
  expect_error([&] { (void)Registry(std::vector<fs::path>{}).load_model("two_body"); }, ErrorKind::not_found,
               "unknown model 'two_body'; available: none (searched no folders)");
  // The build tree: the list includes at least the two plugins of the foundation.
  const std::string msg = error_message([] { (void)build_registry().load_backend("nope"); }, ErrorKind::not_found);
  EXPECT_EQ(msg.rfind("unknown backend 'nope'; available: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("variational"), std::string::npos) << msg;
  expect_error([&] { (void)reg.load_model(""); }, ErrorKind::invalid_input, "an empty model name was given");
}

}  // namespace
