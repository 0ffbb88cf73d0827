// The five CPU backends that the accuracy study and the propagation benchmark compare, linked in
// (no plugin loading): each created once and owned, and named by a reference.
#pragma once

#include <memory>
#include <sens/backend.hpp>
#include <sens/backends/complex_step.hpp>
#include <sens/backends/dual.hpp>
#include <sens/backends/finite_difference.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/variational.hpp>

namespace sens_bench {

struct CpuBackends {
  const std::unique_ptr<sens::SensitivityBackend> variational_owner = sens::backends::variational::create();
  const sens::SensitivityBackend& variational = *variational_owner;
  const std::unique_ptr<sens::SensitivityBackend> dual_owner = sens::backends::dual::create();
  const sens::SensitivityBackend& dual = *dual_owner;
  const std::unique_ptr<sens::SensitivityBackend> hyperdual_owner = sens::backends::hyperdual::create();
  const sens::SensitivityBackend& hyperdual = *hyperdual_owner;
  const std::unique_ptr<sens::SensitivityBackend> finite_difference_owner = sens::backends::finite_difference::create();
  const sens::SensitivityBackend& finite_difference = *finite_difference_owner;
  const std::unique_ptr<sens::SensitivityBackend> complex_step_owner = sens::backends::complex_step::create();
  const sens::SensitivityBackend& complex_step = *complex_step_owner;
};

}  // namespace sens_bench
