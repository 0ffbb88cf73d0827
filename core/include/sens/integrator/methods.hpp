// sens: the integration methods by name, and the run-time dispatch from a sens::Method to the
// tableau type the arithmetic of erk.hpp is compiled for. Host only (the device kernels get
// the tableau as a compile-time choice of the generated source, backends/cuda).
#pragma once

#include <optional>
#include <sens/config.hpp>
#include <sens/integrator/options.hpp>
#include <sens/integrator/rk87_tableau.hpp>
#include <sens/integrator/verner98_tableau.hpp>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE

// Every method, the default first.
inline constexpr Method all_methods[] = {Method::rk87, Method::verner98};

// "rk87" or "verner98" (what --method, the batch input and Python take); "unknown" for a value
// outside the enumeration.
[[nodiscard]] constexpr const char* to_string(Method m) noexcept {
  switch (m) {
    case Method::rk87:
      return "rk87";
    case Method::verner98:
      return "verner98";
  }
  return "unknown";
}

// A one-line description, for `sens list`.
[[nodiscard]] constexpr const char* method_description(Method m) noexcept {
  switch (m) {
    case Method::rk87:
      return "Prince-Dormand RK8(7)13M, 13 stages, order 8 with a 7th-order error estimate (the default)";
    case Method::verner98:
      return "Verner's most efficient 9(8) pair, 16 stages, order 9 with an 8th-order error estimate";
  }
  return "unknown";
}

// The method of a name (exact match), or nothing.
[[nodiscard]] inline std::optional<Method> method_from_string(std::string_view name) noexcept {
  for (Method m : all_methods)
    if (name == to_string(m)) return m;
  return std::nullopt;
}

// The names of every method, in order.
[[nodiscard]] inline std::vector<std::string> method_names() {
  std::vector<std::string> names;
  for (Method m : all_methods) names.emplace_back(to_string(m));
  return names;
}

// "rk87, verner98": the valid names, for error messages.
[[nodiscard]] inline std::string method_names_text() {
  std::string text;
  for (Method m : all_methods) {
    if (!text.empty()) text += ", ";
    text += to_string(m);
  }
  return text;
}

// True iff m is one of the enumerators.
[[nodiscard]] constexpr bool is_valid(Method m) noexcept { return m == Method::rk87 || m == Method::verner98; }

// Calls fn(tableau) with a value of the tableau type of m (Rk87Tableau or Verner98Tableau) and
// returns what it returns: the one place that turns the run-time choice into the compile-time
// tableau. A value outside the enumeration is taken as the default (callers validate first).
template <class Fn>
decltype(auto) with_tableau(Method m, Fn&& fn) {
  if (m == Method::verner98) return fn(Verner98Tableau{});
  return fn(Rk87Tableau{});
}

SENS_END_NAMESPACE
