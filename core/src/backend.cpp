#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sens/backend.hpp>
#include <sens/error.hpp>
#include <sens/parse.hpp>

SENS_BEGIN_NAMESPACE

SensitivityBackend::~SensitivityBackend() = default;
SensitivityBackend::SensitivityBackend(BackendInfo info) : m_info(std::move(info)) {}

void SensitivityBackend::prepare(const Dynamics&, const Problem&) const {}

bool SensitivityBackend::run_batch(const Dynamics&, std::span<const Problem>, std::vector<Result>&) const {
  return false;
}

bool SensitivityBackend::computes(int order) const noexcept {
  return std::find(m_info.orders.begin(), m_info.orders.end(), order) != m_info.orders.end();
}

OptionValues::OptionValues(const SensitivityBackend& backend, const std::map<std::string, std::string>& given)
    : OptionValues(backend.name(), backend.options(), given) {}

OptionValues::OptionValues(std::string_view backend_name, const std::vector<OptionSpec>& specs,
                           const std::map<std::string, std::string>& given)
    : m_backend(backend_name) {
  for (const auto& s : specs) m_values[s.name] = s.default_value;
  for (const auto& [key, value] : given) {
    if (!m_values.count(key)) {
      std::string accepted;
      for (const auto& s : specs) accepted += (accepted.empty() ? "" : ", ") + s.name;
      throw Error(ErrorKind::not_found, fmt::format("backend '{}' has no option '{}'; its options are: {}", m_backend,
                                                    key, accepted.empty() ? std::string("(none)") : accepted));
    }
    m_values[key] = value;
  }
}

const std::string& OptionValues::str(const std::string& key) const {
  auto it = m_values.find(key);
  if (it == m_values.end()) {
    throw Error(ErrorKind::not_found, fmt::format("backend '{}': internal: option '{}' has no spec", m_backend, key));
  }
  return it->second;
}

long OptionValues::integer(const std::string& key, long min, long max) const {
  return parse_integer(str(key), fmt::format("backend '{}': option {}", m_backend, key), min, max);
}

double OptionValues::real(const std::string& key, double min, double max) const {
  const std::string what = fmt::format("backend '{}': option {}", m_backend, key);
  const double v = parse_real(str(key), what);
  if (v < min || v > max)
    throw Error(ErrorKind::invalid_input,
                fmt::format("{} must be in the [{}, {}] range, but '{}' was given", what, min, max, str(key)));
  return v;
}

const std::string& OptionValues::choice(const std::string& key, const std::vector<std::string>& choices) const {
  const std::string& s = str(key);
  for (const auto& c : choices)
    if (c == s) return s;
  throw Error(ErrorKind::invalid_input, fmt::format("backend '{}': option {} must be one of {}, but '{}' was given",
                                                    m_backend, key, fmt::join(choices, "|"), s));
}

SENS_END_NAMESPACE
