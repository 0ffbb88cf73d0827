#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <sens/backends/complex_step.hpp>
#include <sens/backends/dual.hpp>
#include <sens/backends/finite_difference.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/parallel.hpp>
#include <sens/backends/variational.hpp>
#include <sens/error.hpp>
#include <sens/plugin/registry.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <utility>
#if SENS_IN_TREE_CUDA
#include <sens/backends/cuda.hpp>
#endif

namespace sens_in_tree {

namespace {

std::vector<std::string> split(std::string_view list) {
  std::vector<std::string> out;
  while (!list.empty()) {
    const auto semi = list.find(',');
    out.emplace_back(list.substr(0, semi));
    if (semi == std::string_view::npos) break;
    list.remove_prefix(semi + 1);
  }
  return out;
}

using Create = std::unique_ptr<sens::SensitivityBackend> (*)();

const std::vector<std::pair<std::string, Create>>& backend_table() {
  static const std::vector<std::pair<std::string, Create>> table = {
    {sens::backends::variational::name, &sens::backends::variational::create},
    {sens::backends::dual::name, &sens::backends::dual::create},
    {sens::backends::hyperdual::name, &sens::backends::hyperdual::create},
    {sens::backends::finite_difference::name, &sens::backends::finite_difference::create},
    {sens::backends::complex_step::name, &sens::backends::complex_step::create},
    {sens::backends::parallel::name, &sens::backends::parallel::create},
#if SENS_IN_TREE_CUDA
    {sens::backends::cuda::name, &sens::backends::cuda::create},
#endif
  };
  return table;
}

std::mutex& lock() {
  static std::mutex m;
  return m;
}

}  // namespace

const std::vector<std::string>& model_names() {
  static const std::vector<std::string> names = split(SENS_IN_TREE_MODELS);
  return names;
}

std::shared_ptr<const sens::Dynamics> model_ptr(std::string_view name) {
  static std::map<std::string, std::shared_ptr<const sens::Dynamics>, std::less<>> loaded;
  const std::lock_guard<std::mutex> guard(lock());
  if (auto it = loaded.find(name); it != loaded.end()) return it->second;
  const auto& names = model_names();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw sens::Error(sens::ErrorKind::not_found, fmt::format("'{}' is not an in-tree model; the in-tree models are {}",
                                                              name, fmt::join(names, ", ")));
  const sens::Registry registry({SENS_IN_TREE_PLUGIN_DIR});
  std::shared_ptr<const sens::Dynamics> d = registry.load_model(name);
  loaded.emplace(std::string(name), d);
  return d;
}

const sens::Dynamics& model(std::string_view name) { return *model_ptr(name); }

const std::vector<std::string>& backend_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& [name, create] : backend_table()) out.push_back(name);
    return out;
  }();
  return names;
}

const sens::SensitivityBackend& backend(std::string_view name) {
  static std::map<std::string, std::unique_ptr<sens::SensitivityBackend>, std::less<>> made;
  const std::lock_guard<std::mutex> guard(lock());
  if (auto it = made.find(name); it != made.end()) return *it->second;
  for (const auto& [known, create] : backend_table())
    if (known == name) return *made.emplace(known, create()).first->second;
  throw sens::Error(sens::ErrorKind::not_found,
                    fmt::format("'{}' is not an in-tree backend; the in-tree backends are {}", name,
                                fmt::join(backend_names(), ", ")));
}

}  // namespace sens_in_tree
