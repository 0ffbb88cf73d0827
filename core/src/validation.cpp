#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <new>
#include <sens/compare.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/validation.hpp>

SENS_BEGIN_NAMESPACE

const char* to_string(Quantity q) noexcept {
  switch (q) {
    case Quantity::xf:
      return "xf";
    case Quantity::stm:
      return "stm";
    case Quantity::stt:
      return "stt";
    case Quantity::dxf_du:
      return "dxf_du";
  }
  return "?";
}

const char* to_string(ValidationStatus s) noexcept {
  switch (s) {
    case ValidationStatus::reference:
      return "reference";
    case ValidationStatus::ok:
      return "ok";
    case ValidationStatus::mismatch:
      return "MISMATCH";
    case ValidationStatus::approximation:
      return "approximation";
    case ValidationStatus::unavailable:
      return "unavailable";
    case ValidationStatus::failed:
      return "failed";
  }
  return "?";
}

namespace {

// The highest order the backend computes in [1, order], or -1.
int best_order(const SensitivityBackend& b, int order) {
  int best = -1;
  for (int k : b.orders())
    if (k >= 1 && k <= order) best = std::max(best, k);
  return best;
}

bool declares(const SensitivityBackend& b, const std::string& key) {
  const auto& specs = b.options();
  return std::any_of(specs.begin(), specs.end(), [&](const OptionSpec& o) { return o.name == key; });
}

// The backend options of each backend: KEY=VALUE to every backend that declares KEY,
// BACKEND.KEY=VALUE to the backends named BACKEND.
std::vector<std::map<std::string, std::string>> route_options(
    std::span<const std::shared_ptr<const SensitivityBackend>> backends,
    const std::map<std::string, std::string>& given) {
  std::vector<std::map<std::string, std::string>> out(backends.size());
  for (const auto& [key, value] : given) {
    bool used = false;
    for (std::size_t i = 0; i < backends.size(); ++i) {
      const SensitivityBackend& b = *backends[i];
      const std::string prefix = std::string(b.name()) + ".";
      if (key.rfind(prefix, 0) == 0) {
        out[i][key.substr(prefix.size())] = value;  // an unknown key is refused by the backend
        used = true;
      } else if (key.find('.') == std::string::npos && declares(b, key)) {
        out[i][key] = value;
        used = true;
      }
    }
    if (!used) {
      std::vector<std::string> names;
      for (const auto& b : backends) names.emplace_back(b->name());
      throw Error(ErrorKind::not_found,
                  fmt::format("option '{}': none of the backends {} has this option (use BACKEND.KEY=VALUE for one "
                              "backend)",
                              key, fmt::join(names, ",")));
    }
  }
  return out;
}

// Fills the differences of `row` (result r) from the reference result ref.
void compare(BackendValidation& row, const Result& r, const Result& ref, bool controls, double tolerance) {
  auto add = [&](Quantity q, std::optional<double>& slot, const std::vector<double>& a, const std::vector<double>& b) {
    slot = max_relative_difference(a, b);
    row.compared.push_back(q);
    if (!(*slot <= tolerance)) row.beyond_tolerance.push_back(q);  // NaN is beyond
  };
  add(Quantity::xf, row.xf, r.xf, ref.xf);
  if (r.order >= 1 && ref.order >= 1) {
    add(Quantity::stm, row.stm, r.stm, ref.stm);
    if (controls) add(Quantity::dxf_du, row.dxf_du, r.dxf_du, ref.dxf_du);
  }
  if (r.order >= 2 && ref.order >= 2) add(Quantity::stt, row.stt, r.stt, ref.stt);
}

}  // namespace

std::string derivative_lineage(std::string_view backend, const std::map<std::string, std::string>& options) {
  auto option = [&](const char* key, const char* fallback) {
    const auto it = options.find(key);
    return it == options.end() ? std::string(fallback) : it->second;
  };
  if (backend == "variational")
    return option("rhs", "explicit") == "explicit" ? "explicit variational equations" : "forward-mode propagation";
  if (backend == "dual" || backend == "hyperdual") return "forward-mode propagation";
  if (backend == "parallel" || backend == "cuda") return "composed per-step maps";
  if (backend == "finite-difference") return "finite differences";
  if (backend == "complex-step") return "complex step";
  return {};
}

ValidationReport validate_backends(const Dynamics& d,
                                   std::span<const std::shared_ptr<const SensitivityBackend>> backends,
                                   const Problem& problem, const ValidationOptions& options) {
  if (backends.empty()) throw Error(ErrorKind::invalid_input, "no backends to validate");
  if (problem.order != 1 && problem.order != 2) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("validation compares orders 1 or 2, but order {} was asked for", problem.order));
  }
  if (!(options.rounding_per_step >= 0.0) || !std::isfinite(options.rounding_per_step)) {
    throw Error(
        ErrorKind::invalid_input,
        fmt::format("the rounding per step must be a finite number >= 0, but {} was given", options.rounding_per_step));
  }
  if (!(options.tolerance > 0.0) || !std::isfinite(options.tolerance)) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("the tolerance must be a positive finite number, but {} was given", options.tolerance));
  }
  const auto routed = route_options(backends, problem.options);

  ValidationReport report;
  report.model = std::string(d.name());
  report.order = problem.order;
  report.tolerance = options.tolerance;
  std::vector<Problem> problems(backends.size(), problem);
  for (std::size_t i = 0; i < backends.size(); ++i) {
    const SensitivityBackend& b = *backends[i];
    BackendValidation row;
    row.backend = std::string(b.name());
    row.exact = b.exact();
    row.lineage = derivative_lineage(row.backend, routed[i]);
    problems[i].options = routed[i];
    problems[i].order = best_order(b, problem.order);
    if (problems[i].order < 0) {
      row.status = ValidationStatus::unavailable;
      row.message =
          fmt::format("computes no order in [1, {}]; it supports order {}", problem.order, fmt::join(b.orders(), ", "));
      if (!options.skip_unavailable)
        throw Error(ErrorKind::unsupported, fmt::format("backend '{}' {}", row.backend, row.message));
    } else {
      validate(d, b, problems[i]);  // the caller's input: an Error for the whole report
    }
    report.backends.push_back(std::move(row));
  }

  std::vector<Result> results(backends.size());
  for (std::size_t i = 0; i < backends.size(); ++i) {
    BackendValidation& row = report.backends[i];
    if (problems[i].order < 0) continue;
    try {
      results[i] = propagate(d, *backends[i], problems[i]);
      results[i].throw_if_failed();
      row.order = results[i].order;
      row.seconds = results[i].seconds;
      row.steps = results[i].steps;
      row.status = ValidationStatus::ok;  // until compared
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::cancelled) throw;
      row.status = e.kind() == ErrorKind::device ? ValidationStatus::unavailable : ValidationStatus::failed;
      row.message = e.what();
    } catch (const std::bad_alloc&) {
      row.status = ValidationStatus::failed;
      row.message = "out of memory";
    } catch (const std::exception& e) {
      row.status = ValidationStatus::failed;
      row.message = e.what();
    }
  }

  int top = -1;  // the highest order that ran
  for (const auto& row : report.backends)
    if (row.status == ValidationStatus::ok) top = std::max(top, row.order);
  for (std::size_t i = 0; i < report.backends.size() && !report.reference; ++i)
    if (report.backends[i].status == ValidationStatus::ok && report.backends[i].order == top) report.reference = i;

  const bool controls = d.control_dim() > 0;
  report.pass = report.reference.has_value();
  report.limit = options.tolerance;
  if (options.rounding_bound && report.reference) {
    report.rounding_bound = options.rounding_per_step * std::numeric_limits<double>::epsilon() *
                            static_cast<double>(report.backends[*report.reference].steps);
    report.limit = std::max(report.limit, report.rounding_bound);
  }
  for (std::size_t i = 0; i < report.backends.size(); ++i) {
    BackendValidation& row = report.backends[i];
    if (row.status == ValidationStatus::ok) {
      compare(row, results[i], results[*report.reference], controls, report.limit);
      if (i == *report.reference) {
        row.status = ValidationStatus::reference;
      } else if (!row.exact) {
        row.status = ValidationStatus::approximation;
        row.beyond_tolerance.clear();
      } else if (!row.beyond_tolerance.empty()) {
        row.status = ValidationStatus::mismatch;
      }
    }
    row.pass = row.status == ValidationStatus::reference || row.status == ValidationStatus::ok ||
               row.status == ValidationStatus::approximation ||
               (row.status == ValidationStatus::unavailable && options.skip_unavailable);
    report.pass = report.pass && row.pass;
  }
  if (report.reference) {
    const BackendValidation& ref = report.backends[*report.reference];
    std::vector<std::string> same;
    bool others = false;
    for (std::size_t i = 0; i < report.backends.size(); ++i) {
      const BackendValidation& row = report.backends[i];
      if (i == *report.reference || !row.exact || row.order < 0) continue;
      if (!ref.lineage.empty() && row.lineage == ref.lineage)
        same.push_back(row.backend);
      else
        others = true;
    }
    const std::string what = ref.lineage.empty() ? std::string("a backend of its own") : ref.lineage;
    if (!same.empty())
      report.reference_note = fmt::format(
          "{}; {} share(s) its derivative arithmetic, so agreement there is by "
          "construction",
          what, fmt::join(same, ", "));
    else if (others)
      report.reference_note = fmt::format("{}; no exact backend checked shares its derivative arithmetic", what);
    else
      report.reference_note = what;
  }
  return report;
}

SENS_END_NAMESPACE
