#include <fmt/format.h>

#include <cmath>
#include <sens/dynamics.hpp>
#include <sens/error.hpp>
#include <sens/problem.hpp>
#include <string>

SENS_BEGIN_NAMESPACE

Dynamics::~Dynamics() = default;
Monitor::~Monitor() = default;

// A Dynamics written by hand has no compiled state integration: the callers use rhs().
bool Dynamics::integrate_compiled(double, double, double*, const double*, const double*, const IntegratorOptions&,
                                  StepObserver, IntegrationStats&) const {
  return false;
}

std::vector<double> default_parameters(const Dynamics& d) {
  std::vector<double> p;
  for (const ParamSpec& s : d.parameter_specs()) p.push_back(s.default_value);
  return p;
}

int parameter_index(const Dynamics& d, std::string_view name) {
  const auto specs = d.parameter_specs();
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (name == specs[i].name) return static_cast<int>(i);
  std::string accepted;
  for (const ParamSpec& s : specs) accepted += (accepted.empty() ? "" : ", ") + std::string(s.name);
  throw Error(ErrorKind::not_found, fmt::format("model '{}' has no parameter '{}'; its parameters are: {}", d.name(),
                                                name, accepted.empty() ? std::string("(none)") : accepted));
}

namespace {
// "[0, 0.5]", "(0, inf)", ...
std::string range_text(const ParamRange& r) {
  constexpr double big = 1.7976931348623157e308;
  const std::string lo = r.min <= -big ? "-inf" : fmt::format("{}", r.min);
  const std::string hi = r.max >= big ? "inf" : fmt::format("{}", r.max);
  return fmt::format("{}{}, {}{}", r.min_open || r.min <= -big ? "(" : "[", lo, hi,
                     r.max_open || r.max >= big ? ")" : "]");
}
}  // namespace

void check_parameter(const Dynamics& d, int index, double value) {
  const ParamSpec& s = d.parameter_specs()[static_cast<std::size_t>(index)];
  const ParamRange& r = s.range;
  const bool above = r.min_open ? value > r.min : value >= r.min;
  const bool below = r.max_open ? value < r.max : value <= r.max;
  if (!std::isfinite(value) || !above || !below) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("parameter '{}' of model '{}' must be a finite number in the {} range, but a value of {} "
                            "was given",
                            s.name, d.name(), range_text(r), value));
  }
}

void set_parameter(Problem& p, const Dynamics& d, std::string_view name, double value) {
  const int i = parameter_index(d, name);
  check_parameter(d, i, value);
  if (p.params.empty()) p.params = default_parameters(d);
  if (p.params.size() != d.parameter_specs().size()) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("the problem carries {} parameter values, but model '{}' has {} parameters",
                            p.params.size(), d.name(), d.parameter_specs().size()));
  }
  p.params[static_cast<std::size_t>(i)] = value;
}

void Result::throw_if_failed() const {
  if (!ok()) throw IntegrationError(status, t_end, message);
}

std::vector<int> wrt_indices(const Dynamics& d, const Problem& p) {
  std::vector<int> out;
  for (const std::string& name : p.wrt) out.push_back(parameter_index(d, name));
  return out;
}

std::vector<double> parameter_values(const Dynamics& d, const Problem& p) {
  return p.params.empty() ? default_parameters(d) : p.params;
}

SENS_END_NAMESPACE
