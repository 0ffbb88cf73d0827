// Shared pieces of the benchmark programs: the GPU paper's Table 1 orbit and flag parsing.
#pragma once

#include <cstring>
#include <numbers>
#include <sens/elements.hpp>
#include <string>
#include <vector>

namespace sens_bench {

constexpr double k_mu = 398600.4418;  // km^3/s^2, the two_body model's default
constexpr double k_deg = std::numbers::pi / 180.0;

// The seed orbit (GPU paper Table 1): a = 8300 km, e = 0.49, i = 35, RAAN = 20, argp = 9 deg,
// nu = 0, as a Cartesian state about the Earth.
inline std::vector<double> seed_state() {
  sens::OrbitalElements el;
  el.a = 8300.0;
  el.e = 0.49;
  el.i = 35.0 * k_deg;
  el.raan = 20.0 * k_deg;
  el.argp = 9.0 * k_deg;
  el.nu = 0.0;
  const auto x = sens::elements_to_cartesian(el, k_mu);
  return {x.begin(), x.end()};
}

// `--name=value` -> value in `out`; false if `arg` is another flag.
inline bool take_flag(const char* arg, const char* name, std::string& out) {
  const std::size_t n = std::strlen(name);
  if (std::strncmp(arg, name, n) == 0 && arg[n] == '=') {
    out = arg + n + 1;
    return true;
  }
  return false;
}

}  // namespace sens_bench
