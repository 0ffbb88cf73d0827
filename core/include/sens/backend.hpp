// sens: the abstract SensitivityBackend, one derivative method.
#pragma once

#include <map>
#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE

struct BatchOptions;  // batch.hpp

struct OptionSpec {
  std::string name;
  std::string default_value;
  std::string description;
};

// What a backend is: the one source of its name and description (the plugin entry repeats them
// from the same constants), the orders it computes, whether it is exact, and its options.
struct BackendInfo {
  std::string name;
  std::string description;
  std::vector<int> orders;  // of 0, 1, 2
  bool exact = true;        // the exact derivative of the discrete map (to rounding), not an approximation
  std::vector<OptionSpec> options;
  bool parameters = false;  // computes dxf_dp (Problem::wrt) for models whose rhs takes P = T
  bool times = false;       // gives outputs along the way (Problem::times)
};

class SensitivityBackend {
 public:
  virtual ~SensitivityBackend();
  SensitivityBackend(const SensitivityBackend&) = delete;
  SensitivityBackend& operator=(const SensitivityBackend&) = delete;

  [[nodiscard]] const BackendInfo& info() const noexcept { return m_info; }
  [[nodiscard]] std::string_view name() const noexcept { return m_info.name; }
  [[nodiscard]] const std::vector<int>& orders() const noexcept { return m_info.orders; }
  [[nodiscard]] bool exact() const noexcept { return m_info.exact; }
  [[nodiscard]] const std::vector<OptionSpec>& options() const noexcept { return m_info.options; }
  [[nodiscard]] bool computes(int order) const noexcept;

  // One-time setup a propagation needs that is not part of it (a GPU context, a compiled kernel
  // module), called by sens::propagate and sens::propagate_batch after the checks and before the
  // clock of Result::seconds starts, so that `seconds` is the propagation alone; a caller may call
  // it first to pay that cost up front. It may be called many times and from several threads; the
  // default does nothing. Throws sens::Error.
  virtual void prepare(const Dynamics& dynamics, const Problem& problem) const;

 protected:
  explicit SensitivityBackend(BackendInfo info);

  // The method itself, called by sens::propagate (engine.hpp) only, after it has checked the
  // problem against the dynamics and this backend (sizes, finiteness, parameter ranges, order) and
  // resolved the parameters: problem.params holds one value per model parameter. The backend
  // checks its own options (OptionValues). Throws sens::Error.
  [[nodiscard]] virtual Result run(const Dynamics& dynamics, const Problem& problem) const = 0;

  // A batch method of the backend's own (the `cuda` backend's one trajectory per GPU thread),
  // called by sens::propagate_batch (batch.hpp) after it has checked and resolved every problem as
  // for run(): fills `results` (one per problem, in order; each row's numerical failure in its
  // status) and returns true, or returns false to let propagate_batch run them on CPU threads
  // with run() (the default: no batch method, or not for this dynamics / these problems).
  [[nodiscard]] virtual bool run_batch(const Dynamics& dynamics, std::span<const Problem> problems,
                                       std::vector<Result>& results) const;

 private:
  friend Result propagate(const Dynamics& dynamics, const SensitivityBackend& backend, const Problem& problem);
  friend std::vector<Result> propagate_batch(const Dynamics& dynamics, const SensitivityBackend& backend,
                                             std::span<const Problem> problems, const BatchOptions& options);
  BackendInfo m_info;
};

// Option values parsed against a backend's OptionSpec list: an unknown key is an Error naming the
// accepted keys; a missing key takes the documented default.
class OptionValues {
 public:
  OptionValues(const SensitivityBackend& backend, const std::map<std::string, std::string>& given);
  OptionValues(std::string_view backend_name, const std::vector<OptionSpec>& specs,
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
