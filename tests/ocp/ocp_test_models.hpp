// Dynamics for the ocp tests: the in-tree plugins of the two models (sens_in_tree), as the CLI and
// the benchmark load them.
#pragma once

#include <memory>
#include <sens_in_tree/in_tree.hpp>

namespace ocp_test {

inline std::shared_ptr<const sens::Dynamics> shuttle_dynamics() { return sens_in_tree::model_ptr("shuttle_reentry"); }

inline std::shared_ptr<const sens::Dynamics> orbit_raising_dynamics() {
  return sens_in_tree::model_ptr("orbit_raising");
}

}  // namespace ocp_test
