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
#include <system_error>

// The build tree's library and plugin folders (core/CMakeLists.txt). The install prefix is NOT
// compiled in: an installed libsens finds its plugins next to itself, wherever the prefix was
// moved (default_search_path()).
#ifndef SENS_BUILD_LIB_DIR
#define SENS_BUILD_LIB_DIR ""
#endif
#ifndef SENS_BUILD_PLUGIN_DIR
#define SENS_BUILD_PLUGIN_DIR ""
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

// A plugin name: letters, digits, '_' and '-' ('.' separates BACKEND.KEY options), at most 64.
bool is_plugin_name(std::string_view s) {
  if (s.empty() || s.size() > 64) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// The entry's name must be a plugin name and the one its file name says: a file
// sens-model-aa_impostor.so whose entry says two_body would otherwise pose as two_body.
void check_identity(const sens_plugin_entry_v& entry, const fs::path& path) {
  const std::string_view name(entry.name);
  if (!is_plugin_name(name)) {
    throw Error(ErrorKind::plugin,
                fmt::format("plugin '{}' declares the name {:?}, which is not a plugin name (letters, digits, '_' and "
                            "'-', at most 64)",
                            path.string(), std::string(name.substr(0, 200))));
  }
  const PluginKind kind = entry.kind == SENS_PLUGIN_MODEL ? PluginKind::model : PluginKind::backend;
  const std::string expected = std::string(file_prefix(kind)) + std::string(name) + ".so";
  if (path.filename().string() != expected) {
    throw Error(ErrorKind::plugin,
                fmt::format("plugin '{}' declares the {} '{}', but its file name says otherwise; a {} plugin named "
                            "'{}' must be in a file named {}",
                            path.string(), to_string(kind), name, to_string(kind), name, expected));
  }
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
  check_identity(*entry, path);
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
  message[sizeof message - 1] = '\0';  // a plugin that filled the buffer did not terminate it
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

// The folder of the libsens this code runs in, found at run time (the path the dynamic loader
// opened it by, resolved); empty if the loader cannot say.
fs::path libsens_dir() {
  static const char anchor = 0;  // any object defined in libsens
  Dl_info info{};
  if (dladdr(&anchor, &info) == 0 || !info.dli_fname || !*info.dli_fname) return {};
  std::error_code ec;
  const fs::path lib = fs::canonical(fs::path(info.dli_fname), ec);
  return ec ? fs::path() : lib.parent_path();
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
  // A libsens in the build tree uses the build tree's plugins; an installed one those of its own
  // prefix, <libdir>/sens/plugins next to it, so that a moved prefix still finds its plugins.
  const fs::path lib_dir = libsens_dir();
  if (lib_dir.empty()) return out;
  std::error_code ec;
  if (*SENS_BUILD_LIB_DIR && fs::equivalent(lib_dir, fs::path(SENS_BUILD_LIB_DIR), ec)) {
    if (*SENS_BUILD_PLUGIN_DIR) out.emplace_back(SENS_BUILD_PLUGIN_DIR);
  } else {
    out.push_back(lib_dir / "sens" / "plugins");
  }
  return out;
}

}  // namespace

Registry::Registry() : m_search_path(default_search_path()) {}
Registry::Registry(std::vector<fs::path> search_path) : m_search_path(std::move(search_path)) {}

PluginScan Registry::scan() const {
  PluginScan out;
  std::map<std::pair<int, std::string>, fs::path> winner;
  for (const auto& dir : m_search_path) {
    std::error_code ec;
    const auto st = fs::status(dir, ec);
    if (st.type() == fs::file_type::not_found) continue;  // e.g. an install prefix never installed to
    if (ec) {
      out.problems.push_back({dir, fmt::format("cannot read the plugin folder: {}", ec.message())});
      continue;
    }
    if (!fs::is_directory(st)) {
      out.problems.push_back({dir, "is on the plugin search path but is not a folder"});
      continue;
    }
    std::vector<fs::path> files;
    fs::directory_iterator it(dir, ec);
    for (fs::directory_iterator end; !ec && it != end; it.increment(ec)) {
      const auto name = it->path().filename().string();
      if (name.rfind("sens-", 0) == 0 && it->path().extension() == ".so") files.push_back(it->path());
    }
    if (ec) {
      out.problems.push_back({dir, fmt::format("cannot read the plugin folder: {}", ec.message())});
      continue;
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      try {
        PluginInfo info = inspect_plugin(f);
        const auto [pos, first] = winner.insert({{static_cast<int>(info.kind), info.name}, f});
        if (first) {
          out.plugins.push_back(std::move(info));
        } else {
          info.shadowed_by = pos->second;
          out.shadowed.push_back(std::move(info));
        }
      } catch (const Error& e) {
        out.problems.push_back({f, e.what()});
      }
    }
  }
  return out;
}

std::vector<PluginInfo> Registry::discover(std::vector<PluginProblem>* problems) const {
  PluginScan s = scan();
  if (problems) problems->insert(problems->end(), s.problems.begin(), s.problems.end());
  return std::move(s.plugins);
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
  auto d = create_object<Dynamics>(open_plugin(path), path, PluginKind::model);
  // What every backend relies on: at least one state component, no negative control count.
  if (d->state_dim() < 1 || d->control_dim() < 0) {
    throw Error(ErrorKind::plugin,
                fmt::format("model plugin '{}' declares {} state components and {} controls; a model needs at least "
                            "one state component and no negative number of controls",
                            path.string(), d->state_dim(), d->control_dim()));
  }
  for (const ParamSpec& s : d->parameter_specs()) {
    if (!s.name || !s.unit || !s.description) {
      throw Error(ErrorKind::plugin,
                  fmt::format("model plugin '{}' declares a parameter without a name, unit or description (null "
                              "pointer)",
                              path.string()));
    }
  }
  return d;
}

std::shared_ptr<SensitivityBackend> Registry::load_backend(std::string_view name_or_path) const {
  const auto path = resolve(PluginKind::backend, name_or_path);
  return create_object<SensitivityBackend>(open_plugin(path), path, PluginKind::backend);
}

PluginInfo inspect_plugin(const fs::path& path) { return info_of(open_plugin(path), path); }

SENS_END_NAMESPACE
