// Plugin discovery and loading with Boost.DLL (std::filesystem flavour).
#define BOOST_DLL_USE_STD_FS
#include <dlfcn.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sens/plugin/abi.h>

#include <algorithm>
#include <boost/dll/shared_library.hpp>
#include <cstdlib>
#include <map>
#include <sens/error.hpp>
#include <sens/plugin/registry.hpp>
#include <set>
#include <system_error>

#ifndef SENS_BUILD_PLUGIN_DIR
#define SENS_BUILD_PLUGIN_DIR ""
#endif
#ifndef SENS_INSTALL_PLUGIN_DIR
#define SENS_INSTALL_PLUGIN_DIR ""
#endif

SENS_BEGIN_NAMESPACE

namespace fs = std::filesystem;

const char* to_string(PluginKind kind) noexcept { return kind == PluginKind::model ? "model" : "backend"; }

namespace {

constexpr const char* file_prefix(PluginKind kind) {
  return kind == PluginKind::model ? "sens-model-" : "sens-backend-";
}

bool looks_like_path(std::string_view s) {
  return s.find('/') != std::string_view::npos || (s.size() > 3 && s.substr(s.size() - 3) == ".so");
}

// A loaded library and its validated entry.
struct Loaded {
  std::shared_ptr<boost::dll::shared_library> lib;
  const sens_plugin_entry_v* entry = nullptr;
};

Loaded open_plugin(const fs::path& path) {
  std::error_code fec;
  if (!fs::exists(path, fec)) {
    throw Error(ErrorKind::plugin, fmt::format("plugin file '{}' does not exist", path.string()));
  }
  if (!fs::is_regular_file(path, fec)) {
    throw Error(ErrorKind::plugin, fmt::format("plugin path '{}' is not a regular file", path.string()));
  }
  auto lib = std::make_shared<boost::dll::shared_library>();
  boost::dll::fs::error_code ec;
  lib->load(path, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local, ec);
  if (ec || !lib->is_loaded()) {
    // Boost.DLL reports every dlopen() failure as "Bad file descriptor"; the dynamic loader's own
    // words name the defect (invalid ELF header, file too short, undefined symbol, a missing
    // dependency), so ask it on this error path.
    std::string reason = ec ? ec.message() : std::string("unknown error");
    dlerror();  // clear any stale message
    if (void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      dlclose(handle);
    } else if (const char* why = dlerror()) {
      reason = why;
    }
    throw Error(ErrorKind::plugin, fmt::format("'{}' is not a loadable shared library: {}", path.string(), reason));
  }
  if (!lib->has(SENS_PLUGIN_ENTRY_SYMBOL)) {
    throw Error(ErrorKind::plugin,
                fmt::format("'{}' is a shared library but not a sens plugin (it exports no '{}' symbol)", path.string(),
                            SENS_PLUGIN_ENTRY_SYMBOL));
  }
  const auto* entry = &lib->get<const sens_plugin_entry_v>(SENS_PLUGIN_ENTRY_SYMBOL);
  // The ABI version is the first field and the only one read before it is checked.
  if (entry->abi_version != SENS_ABI_VERSION) {
    throw Error(
        ErrorKind::plugin,
        fmt::format(
            "plugin '{}' was built for sens plugin ABI version {}, but this sens uses version {}; rebuild the plugin",
            path.string(), entry->abi_version, SENS_ABI_VERSION));
  }
  if (entry->kind != SENS_PLUGIN_MODEL && entry->kind != SENS_PLUGIN_BACKEND) {
    throw Error(ErrorKind::plugin,
                fmt::format("plugin '{}' declares an unknown kind {} (expected 1 = model or 2 = backend)",
                            path.string(), entry->kind));
  }
  if (!entry->name || !entry->create || !entry->destroy) {
    throw Error(ErrorKind::plugin,
                fmt::format("plugin '{}' has an incomplete entry (name, create or destroy missing)", path.string()));
  }
  return {std::move(lib), entry};
}

PluginInfo info_of(const Loaded& l, const fs::path& path) {
  PluginInfo info;
  info.name = l.entry->name;
  info.description = l.entry->description ? l.entry->description : "";
  info.build_info = l.entry->build_info ? l.entry->build_info : "";
  info.kind = l.entry->kind == SENS_PLUGIN_MODEL ? PluginKind::model : PluginKind::backend;
  info.path = path;
  return info;
}

template <class T>
std::shared_ptr<T> create_object(const Loaded& l, const fs::path& path, PluginKind expected) {
  const PluginKind kind = l.entry->kind == SENS_PLUGIN_MODEL ? PluginKind::model : PluginKind::backend;
  if (kind != expected) {
    throw Error(ErrorKind::plugin, fmt::format("'{}' is a {} plugin ('{}'), but a {} was expected", path.string(),
                                               to_string(kind), l.entry->name, to_string(expected)));
  }
  char message[1024] = {0};
  void* raw = l.entry->create(message, sizeof message);
  if (!raw) {
    throw Error(ErrorKind::plugin, fmt::format("plugin '{}' failed to create its {}: {}", l.entry->name,
                                               to_string(kind), message[0] ? message : "no reason given"));
  }
  // The deleter holds the library: it is unloaded only after the object is destroyed by the
  // plugin that made it.
  auto lib = l.lib;
  auto destroy = l.entry->destroy;
  return std::shared_ptr<T>(static_cast<T*>(raw), [lib, destroy](T* p) { destroy(p); });
}

std::vector<fs::path> default_search_path() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("SENS_PLUGIN_PATH")) {
    std::string_view s(env);
    while (!s.empty()) {
      const auto colon = s.find(':');
      const auto part = s.substr(0, colon);
      if (!part.empty()) out.emplace_back(std::string(part));
      if (colon == std::string_view::npos) break;
      s.remove_prefix(colon + 1);
    }
  }
  if (*SENS_BUILD_PLUGIN_DIR) out.emplace_back(SENS_BUILD_PLUGIN_DIR);
  if (*SENS_INSTALL_PLUGIN_DIR) out.emplace_back(SENS_INSTALL_PLUGIN_DIR);
  return out;
}

}  // namespace

Registry::Registry() : m_search_path(default_search_path()) {}
Registry::Registry(std::vector<fs::path> search_path) : m_search_path(std::move(search_path)) {}

std::vector<PluginInfo> Registry::discover(std::vector<PluginProblem>* problems) const {
  std::vector<PluginInfo> out;
  std::set<std::pair<int, std::string>> seen;
  for (const auto& dir : m_search_path) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const auto name = it->path().filename().string();
      if (name.rfind("sens-", 0) == 0 && it->path().extension() == ".so") files.push_back(it->path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      try {
        const auto info = inspect_plugin(f);
        if (seen.insert({static_cast<int>(info.kind), info.name}).second) out.push_back(info);
      } catch (const Error& e) {
        if (problems) problems->push_back({f, e.what()});
      }
    }
  }
  return out;
}

fs::path Registry::resolve(PluginKind kind, std::string_view name_or_path) const {
  if (name_or_path.empty()) {
    throw Error(ErrorKind::invalid_input, fmt::format("an empty {} name was given", to_string(kind)));
  }
  if (looks_like_path(name_or_path)) return fs::path(std::string(name_or_path));
  const std::string file = std::string(file_prefix(kind)) + std::string(name_or_path) + ".so";
  for (const auto& dir : m_search_path) {
    std::error_code ec;
    const auto candidate = dir / file;
    if (fs::exists(candidate, ec)) return candidate;
  }
  std::vector<std::string> available;
  for (const auto& info : discover()) {
    if (info.kind == kind) available.push_back(info.name);
  }
  std::vector<std::string> dirs;
  for (const auto& d : m_search_path) dirs.push_back(d.string());
  throw Error(ErrorKind::not_found,
              fmt::format("unknown {} '{}'; available: {} (searched {})", to_string(kind), name_or_path,
                          available.empty() ? std::string("none") : fmt::format("{}", fmt::join(available, ", ")),
                          dirs.empty() ? std::string("no folders") : fmt::format("{}", fmt::join(dirs, ":"))));
}

std::shared_ptr<Dynamics> Registry::load_model(std::string_view name_or_path) const {
  const auto path = resolve(PluginKind::model, name_or_path);
  return create_object<Dynamics>(open_plugin(path), path, PluginKind::model);
}

std::shared_ptr<SensitivityBackend> Registry::load_backend(std::string_view name_or_path) const {
  const auto path = resolve(PluginKind::backend, name_or_path);
  return create_object<SensitivityBackend>(open_plugin(path), path, PluginKind::backend);
}

PluginInfo inspect_plugin(const fs::path& path) { return info_of(open_plugin(path), path); }

SENS_END_NAMESPACE
