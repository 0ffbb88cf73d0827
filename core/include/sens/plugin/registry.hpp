// sens: finding and loading plugins.
//
// A plugin is found by path (anything containing '/' or ending in ".so") or by name. A name is
// looked up as `sens-model-<name>.so` / `sens-backend-<name>.so` in, in order:
//   1. each folder of the environment variable SENS_PLUGIN_PATH (':'-separated),
//   2. the build tree's plugin folder (compiled in),
//   3. the install prefix's lib/sens/plugins (compiled in).
// Objects returned keep their library loaded for as long as they live, and are destroyed by the
// plugin that made them.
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

struct PluginInfo {
  std::string name;
  std::string description;
  std::string build_info;
  PluginKind kind = PluginKind::model;
  std::filesystem::path path;
};

// A file in a plugin folder that could not be read as a sens plugin, and why.
struct PluginProblem {
  std::filesystem::path path;
  std::string reason;
};

class Registry {
 public:
  // The default search path: SENS_PLUGIN_PATH, then the build tree, then the install prefix.
  Registry();
  explicit Registry(std::vector<std::filesystem::path> search_path);

  [[nodiscard]] const std::vector<std::filesystem::path>& search_path() const noexcept { return m_search_path; }

  // Every loadable plugin on the search path (the first of each kind and name wins); files that
  // look like plugins but fail to load are reported in `problems` instead of stopping the scan.
  [[nodiscard]] std::vector<PluginInfo> discover(std::vector<PluginProblem>* problems = nullptr) const;

  [[nodiscard]] std::shared_ptr<Dynamics> load_model(std::string_view name_or_path) const;
  [[nodiscard]] std::shared_ptr<SensitivityBackend> load_backend(std::string_view name_or_path) const;

  // The file a name or path resolves to, or an Error(not_found) listing what is available.
  [[nodiscard]] std::filesystem::path resolve(PluginKind kind, std::string_view name_or_path) const;

 private:
  std::vector<std::filesystem::path> m_search_path;
};

// Reads a plugin's entry without creating anything; throws Error(plugin) for a file that is
// missing, not a shared library, not a sens plugin, or of another ABI version.
[[nodiscard]] PluginInfo inspect_plugin(const std::filesystem::path& path);

SENS_END_NAMESPACE
