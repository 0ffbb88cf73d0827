// sens: the abstract SensitivityBackend, one derivative method.
#pragma once

#include <map>
#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE

struct OptionSpec {
  std::string name;
  std::string default_value;
  std::string description;
};

class SensitivityBackend {
 public:
  virtual ~SensitivityBackend();

  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] virtual std::string_view description() const = 0;
  // The orders (0, 1, 2) this backend computes.
  [[nodiscard]] virtual std::vector<int> orders() const = 0;
  // True when the result is the exact derivative of the discrete map (to rounding), false for
  // approximations such as finite differences.
  [[nodiscard]] virtual bool exact() const = 0;
  // True when the backend fills Result::dxf_du for models with controls.
  [[nodiscard]] virtual bool control_sensitivities() const = 0;
  [[nodiscard]] virtual std::vector<OptionSpec> options() const = 0;

  // Propagates `problem` through `dynamics`. The caller (sens::propagate) has validated the
  // problem against the dynamics; the backend validates its own options. Throws sens::Error.
  [[nodiscard]] virtual Result propagate(const Dynamics& dynamics, const Problem& problem) const = 0;

 protected:
  SensitivityBackend() = default;
};

// Option values parsed against a backend's OptionSpec list: an unknown key is an Error naming the
// accepted keys; a missing key takes the documented default.
class OptionValues {
 public:
  OptionValues(std::string_view backend, const std::vector<OptionSpec>& specs,
               const std::map<std::string, std::string>& given);
  [[nodiscard]] const std::string& str(const std::string& key) const;
  // Parses an integer / double, naming the key, the value and the expected range on failure.
  [[nodiscard]] long integer(const std::string& key, long min, long max) const;
  [[nodiscard]] double real(const std::string& key, double min, double max) const;
  // One of `choices`, or an Error listing them.
  [[nodiscard]] const std::string& choice(const std::string& key, const std::vector<std::string>& choices) const;

 private:
  std::string m_backend;
  std::map<std::string, std::string> m_values;
};

SENS_END_NAMESPACE
