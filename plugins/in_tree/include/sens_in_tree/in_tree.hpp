// The in-tree models and backends for the tests and the benchmarks, by name: one list, each model
// and each backend compiled once. A model is the build tree's plugin of that name
// (plugins/CMakeLists.txt compiles each model exactly once, there), loaded on first use; a backend
// is the implementation library the catalog links (backends/CMakeLists.txt), created on first use.
// An unknown name is an Error(not_found) listing the known ones, never a silent stand-in.
// Safe to call from several threads; the objects live as long as the process.
#pragma once

#include <memory>
#include <sens/backend.hpp>
#include <sens/dynamics.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace sens_in_tree {

// The in-tree model `name` (two_body, two_body_j2, cr3bp, orbit_raising, shuttle_reentry).
[[nodiscard]] const sens::Dynamics& model(std::string_view name);
[[nodiscard]] std::shared_ptr<const sens::Dynamics> model_ptr(std::string_view name);
// Every in-tree model, in the order plugins/CMakeLists.txt declares them.
[[nodiscard]] const std::vector<std::string>& model_names();

// The in-tree backend `name` (variational, dual, hyperdual, finite-difference, complex-step,
// parallel, and cuda where the CUDA backend is built).
[[nodiscard]] const sens::SensitivityBackend& backend(std::string_view name);
// Every in-tree backend of this build.
[[nodiscard]] const std::vector<std::string>& backend_names();

}  // namespace sens_in_tree
