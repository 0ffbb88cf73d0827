// sens: the adaptive embedded explicit Runge-Kutta integrator, host and device: the stepper (the
// stages of one step and its error estimate), the controller (accept or reject, the next step
// size) and the driver (the loop of attempts and its outcomes). The host's checked entry points
// are in integrate.hpp.
#pragma once

#include <sens/integrator/controller.hpp>
#include <sens/integrator/driver.hpp>
#include <sens/integrator/stepper.hpp>
