// sens: finding and loading plugins.
//
// A plugin is found by path (anything containing '/' or ending in ".so") or by name. A name is
// looked up as `sens-model-<name>.so` / `sens-backend-<name>.so` in, in order:
//   1. each folder of the environment variable SENS_PLUGIN_PATH (':'-separated),
//   2. the plugins of the libsens in use, located at run time (dladdr): the build tree's plugin
//      folder for a libsens in the build tree, else <dir of libsens>/sens/plugins, i.e.
//      <prefix>/<libdir>/sens/plugins of the install, wherever the prefix has been moved.
// The first file of a name wins; the later ones are shadowed (scan() lists them). A plugin's file
// name must be what its entry says, `sens-<kind>-<name>.so`, and its name a plugin name (letters,
// digits, '_' and '-', at most 64), so that a file cannot pose as another plugin.
// Objects returned keep their library loaded for as long as they live, and are destroyed by the
// plugin that made them. A model whose dimensions are impossible (a state of fewer than one
// component, a negative control count) is refused at load.
#pragma once

#include <filesystem>
#include <memory>
#include <sens/backend.hpp>
#include <sens/dynamics.hpp>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE

enum class PluginKind { model = 1, backend = 2 };
[[nodiscard]] const char* to_string(PluginKind kind) noexcept;

// What a plugin's entry says, as the plugin wrote it: description and build_info may hold any
// bytes (escape them before printing to a terminal).
struct PluginInfo {
  std::string name;
  std::string description;
  std::string build_info;
  PluginKind kind = PluginKind::model;
  std::filesystem::path path;
  std::filesystem::path shadowed_by;  // scan(): the file of the same kind and name that wins; empty for a winner
};

// A file in a plugin folder that could not be read as a sens plugin, or a folder of the search
// path that could not be read, and why.
struct PluginProblem {
  std::filesystem::path path;
  std::string reason;
};

// Everything on the search path: the plugins that a name resolves to (in search order), those
// they shadow, and the files and folders that could not be read.
struct PluginScan {
  std::vector<PluginInfo> plugins;
  std::vector<PluginInfo> shadowed;
  std::vector<PluginProblem> problems;
};

class Registry {
 public:
  // The default search path: SENS_PLUGIN_PATH, then the plugins of this libsens (the build tree's
  // or the install prefix's, see the top of this file).
  Registry();
  explicit Registry(std::vector<std::filesystem::path> search_path);

  [[nodiscard]] const std::vector<std::filesystem::path>& search_path() const noexcept { return m_search_path; }

  // Every loadable plugin on the search path (the first of each kind and name wins); files that
  // look like plugins but fail to load, and folders that exist but cannot be read, are reported in
  // `problems` instead of stopping the scan. A missing folder is not a problem.
  [[nodiscard]] std::vector<PluginInfo> discover(std::vector<PluginProblem>* problems = nullptr) const;
  // The same, with the shadowed plugins.
  [[nodiscard]] PluginScan scan() const;

  [[nodiscard]] std::shared_ptr<Dynamics> load_model(std::string_view name_or_path) const;
  [[nodiscard]] std::shared_ptr<SensitivityBackend> load_backend(std::string_view name_or_path) const;

  // The file a name or path resolves to, or an Error(not_found) listing what is available.
  [[nodiscard]] std::filesystem::path resolve(PluginKind kind, std::string_view name_or_path) const;

 private:
  std::vector<std::filesystem::path> m_search_path;
};

// Reads a plugin's entry without creating anything; throws Error(plugin) for a file that is
// missing, not a shared library, not a sens plugin, of another ABI version, or whose entry's name
// is not a plugin name or not the one its file name says.
[[nodiscard]] PluginInfo inspect_plugin(const std::filesystem::path& path);

SENS_END_NAMESPACE
