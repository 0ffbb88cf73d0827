#include <fmt/format.h>

#include <cmath>
#include <sens/integrator/integrate.hpp>

SENS_BEGIN_NAMESPACE

namespace {

[[noreturn]] void refuse(const std::string& what) { throw Error(ErrorKind::invalid_input, what); }

void check_magnitude(double v, const char* name, const char* meaning) {
  if (!(v >= 0.0) || !std::isfinite(v))
    refuse(fmt::format("{} must be a finite number >= 0 ({}), but a value of {} was given", name, meaning, v));
}

}  // namespace

void check_integrator_options(const IntegratorOptions& opt) {
  check_magnitude(opt.rtol, "rtol", "the relative tolerance");
  check_magnitude(opt.atol, "atol", "the absolute tolerance");
  if (opt.rtol == 0.0 && opt.atol == 0.0) refuse("rtol and atol must not both be 0");
  if (opt.max_steps < 1)
    refuse(fmt::format("max_steps must be at least 1, but a value of {} was given", opt.max_steps));
  check_magnitude(opt.min_step, "min_step", "0: no floor but the resolution of t");
  check_magnitude(opt.max_step, "max_step", "0: no cap");
  check_magnitude(opt.initial_step, "initial_step", "a magnitude; 0: the automatic starting step");
  if (!(opt.safety > 0.0 && opt.safety <= 1.0))
    refuse(fmt::format("safety must be in the (0, 1] range, but a value of {} was given", opt.safety));
  if (!(opt.fac_min > 0.0 && opt.fac_min <= 1.0))
    refuse(fmt::format("fac_min must be in the (0, 1] range, but a value of {} was given", opt.fac_min));
  if (!(opt.fac_max >= 1.0) || !std::isfinite(opt.fac_max))
    refuse(fmt::format("fac_max must be a finite number >= 1, but a value of {} was given", opt.fac_max));
  if (!is_valid(opt.method))
    refuse(fmt::format("method must be one of {}, but the value {} was given", method_names_text(),
                       static_cast<int>(opt.method)));
}

void check_integration(int n, int n_err, double t0, double tf, const IntegratorOptions& opt) {
  if (n < 1) refuse(fmt::format("the state dimension n must be at least 1, but a value of {} was given", n));
  if (n_err < 1 || n_err > n)
    refuse(fmt::format("n_err must be in the [1, {}] range, but a value of {} was given", n, n_err));
  if (!std::isfinite(t0)) refuse(fmt::format("t0 must be finite, but a value of {} was given", t0));
  if (!std::isfinite(tf)) refuse(fmt::format("tf must be finite, but a value of {} was given", tf));
  check_integrator_options(opt);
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
          "the right-hand side or the sensitivities became non-finite (NaN or infinity) at t = {:.17g} while "
          "integrating from {:.17g} to {:.17g}",
          s.t_end, t0, tf);
    case IntegrationStatus::cancelled:
      return fmt::format("stopped on request at t = {:.17g} while integrating from {:.17g} to {:.17g}", s.t_end, t0,
                         tf);
  }
  return "unknown integration status";
}

SENS_END_NAMESPACE
