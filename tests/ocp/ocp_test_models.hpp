// Dynamics for the ocp tests: the two model headers wrapped by the core's model adapter (the
// tests link the models directly; the CLI and the benchmark load the same models as plugins).
#pragma once

#include <memory>
#include <sens/model_adapter.hpp>
#include <sens/models/orbit_raising.hpp>
#include <sens/models/shuttle_reentry.hpp>

namespace ocp_test {

inline std::shared_ptr<const sens::Dynamics> shuttle_dynamics() {
  return std::make_shared<sens::ModelDynamics<sens::models::ShuttleReentry>>();
}

inline std::shared_ptr<const sens::Dynamics> orbit_raising_dynamics() {
  return std::make_shared<sens::ModelDynamics<sens::models::OrbitRaising>>();
}

}  // namespace ocp_test
