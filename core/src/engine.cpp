#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sens/engine.hpp>
#include <sens/error.hpp>

SENS_BEGIN_NAMESPACE

namespace {
void check_finite(const std::vector<double>& v, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw Error(ErrorKind::invalid_input,
                  fmt::format("{} component {} must be finite, but a value of {} was given", what, i, v[i]));
    }
  }
}
}  // namespace

void validate(const Dynamics& d, const SensitivityBackend& b, const Problem& p) {
  const int n = d.state_dim();
  const int m = d.control_dim();
  if (static_cast<int>(p.x0.size()) != n) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("model '{}' has a state of {} components, but {} were given", d.name(), n, p.x0.size()));
  }
  if (static_cast<int>(p.u.size()) != m) {
    if (m == 0) {
      throw Error(ErrorKind::invalid_input,
                  fmt::format("model '{}' has no controls, but {} control values were given", d.name(), p.u.size()));
    }
    throw Error(ErrorKind::invalid_input,
                fmt::format("model '{}' has {} controls, but {} were given", d.name(), m, p.u.size()));
  }
  check_finite(p.x0, "initial state");
  check_finite(p.u, "control");
  if (!std::isfinite(p.t0))
    throw Error(ErrorKind::invalid_input, fmt::format("t0 must be finite, but a value of {} was given", p.t0));
  if (!std::isfinite(p.tf))
    throw Error(ErrorKind::invalid_input, fmt::format("tf must be finite, but a value of {} was given", p.tf));
  const auto& io = p.integrator;
  if (!(io.rtol > 0.0) || !std::isfinite(io.rtol)) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("rtol must be a positive finite number, but a value of {} was given", io.rtol));
  }
  if (!(io.atol > 0.0) || !std::isfinite(io.atol)) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("atol must be a positive finite number, but a value of {} was given", io.atol));
  }
  if (io.max_steps < 1)
    throw Error(ErrorKind::invalid_input,
                fmt::format("max_steps must be at least 1, but a value of {} was given", io.max_steps));
  if (!(io.min_step >= 0.0))
    throw Error(ErrorKind::invalid_input,
                fmt::format("min_step must be >= 0, but a value of {} was given", io.min_step));
  if (p.order < 0 || p.order > 2) {
    throw Error(ErrorKind::invalid_input, fmt::format("order must be 0, 1 or 2, but a value of {} was given", p.order));
  }
  const auto orders = b.orders();
  if (std::find(orders.begin(), orders.end(), p.order) == orders.end()) {
    throw Error(ErrorKind::unsupported, fmt::format("backend '{}' does not compute order {}; it supports order {}",
                                                    b.name(), p.order, fmt::join(orders, ", ")));
  }
}

Result propagate(const Dynamics& d, const SensitivityBackend& b, const Problem& p) {
  validate(d, b, p);
  const auto start = std::chrono::steady_clock::now();
  Result r = b.propagate(d, p);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

std::string describe_failure(const IntegrationStats& s, double t0, double tf) {
  switch (s.status) {
    case IntegrationStatus::success:
      return "success";
    case IntegrationStatus::step_size_underflow:
      return fmt::format("step-size underflow at t = {:.17g} (step {:.3g}) while integrating from {:.17g} to {:.17g}",
                         s.t_end, s.last_step, t0, tf);
    case IntegrationStatus::too_many_steps:
      return fmt::format(
          "too many steps ({} accepted, {} rejected) at t = {:.17g} while integrating from {:.17g} to {:.17g}", s.steps,
          s.rejected_steps, s.t_end, t0, tf);
    case IntegrationStatus::non_finite:
      return fmt::format(
          "the right-hand side became non-finite (NaN or infinity) at t = {:.17g} while integrating from {:.17g} to "
          "{:.17g}",
          s.t_end, t0, tf);
  }
  return "unknown integration status";
}

SENS_END_NAMESPACE
