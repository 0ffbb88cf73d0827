#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sens/elements.hpp>
#include <sens/error.hpp>

SENS_BEGIN_NAMESPACE

namespace {
void require(bool ok, const std::string& message) {
  if (!ok) throw Error(ErrorKind::invalid_input, message);
}
}  // namespace

std::array<double, 6> elements_to_cartesian(const OrbitalElements& el, double mu) {
  require(std::isfinite(mu) && mu > 0.0,
          fmt::format("mu must be positive and finite, but a value of {} was given", mu));
  const double vals[] = {el.a, el.e, el.i, el.raan, el.argp, el.nu};
  const char* names[] = {"a", "e", "i", "raan", "argp", "nu"};
  for (int k = 0; k < 6; ++k)
    require(std::isfinite(vals[k]),
            fmt::format("element {} must be finite, but a value of {} was given", names[k], vals[k]));
  require(el.e >= 0.0, fmt::format("eccentricity e must be >= 0, but a value of {} was given", el.e));
  require(el.e != 1.0, "eccentricity e = 1 (parabolic orbit) is not supported; use Cartesian --state");
  if (el.e < 1.0) {
    require(el.a > 0.0, fmt::format("semi-major axis a must be positive for e < 1, but a value of {} was given", el.a));
  } else {
    require(
        el.a < 0.0,
        fmt::format("semi-major axis a must be negative for a hyperbolic orbit (e > 1), but a value of {} was given",
                    el.a));
  }
  // Semi-latus rectum p = a (1 - e^2) > 0 in both cases.
  const double p = el.a * (1.0 - el.e * el.e);
  const double denom = 1.0 + el.e * std::cos(el.nu);
  require(denom > 0.0,
          fmt::format("true anomaly nu = {} rad lies beyond the asymptote of the hyperbola (e = {})", el.nu, el.e));
  const double r = p / denom;
  // Perifocal frame (P towards periapsis, Q 90 deg ahead in the orbit plane).
  const double rp = r * std::cos(el.nu), rq = r * std::sin(el.nu);
  const double sp = std::sqrt(mu / p);
  const double vp = -sp * std::sin(el.nu), vq = sp * (el.e + std::cos(el.nu));
  // Rotation perifocal -> inertial: R3(-raan) R1(-i) R3(-argp).
  const double cO = std::cos(el.raan), sO = std::sin(el.raan);
  const double ci = std::cos(el.i), si = std::sin(el.i);
  const double cw = std::cos(el.argp), sw = std::sin(el.argp);
  const double P[3] = {cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si};
  const double Q[3] = {-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si};
  std::array<double, 6> x{};
  for (int k = 0; k < 3; ++k) {
    x[k] = rp * P[k] + rq * Q[k];
    x[3 + k] = vp * P[k] + vq * Q[k];
  }
  return x;
}

OrbitalElements cartesian_to_elements(const std::array<double, 6>& x, double mu) {
  require(std::isfinite(mu) && mu > 0.0,
          fmt::format("mu must be positive and finite, but a value of {} was given", mu));
  const double pi = std::numbers::pi;
  const double* r = x.data();
  const double* v = x.data() + 3;
  const double rn = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  const double vn2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  require(rn > 0.0, "position must not be zero");
  const double h[3] = {r[1] * v[2] - r[2] * v[1], r[2] * v[0] - r[0] * v[2], r[0] * v[1] - r[1] * v[0]};
  const double hn = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
  require(hn > 0.0, "angular momentum is zero (rectilinear motion): elements are undefined");
  const double rv = r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
  double evec[3];
  for (int k = 0; k < 3; ++k) evec[k] = ((vn2 - mu / rn) * r[k] - rv * v[k]) / mu;
  OrbitalElements el;
  el.e = std::sqrt(evec[0] * evec[0] + evec[1] * evec[1] + evec[2] * evec[2]);
  const double energy = vn2 / 2.0 - mu / rn;
  el.a = -mu / (2.0 * energy);
  el.i = std::acos(std::clamp(h[2] / hn, -1.0, 1.0));
  const double node[3] = {-h[1], h[0], 0.0};
  const double nn = std::hypot(node[0], node[1]);
  constexpr double tiny = 1e-12;
  const bool equatorial = nn < tiny * hn;
  const bool circular = el.e < tiny;
  auto angle = [](const double* a, const double* b, double an, double bn) {
    return std::acos(std::clamp((a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (an * bn), -1.0, 1.0));
  };
  // Conventions: equatorial -> raan = 0 and the node direction is the x axis; circular ->
  // argp = 0 and nu is measured from the node.
  double nodedir[3] = {1.0, 0.0, 0.0};
  if (!equatorial) {
    el.raan = std::atan2(node[1], node[0]);
    if (el.raan < 0) el.raan += 2 * pi;
    nodedir[0] = node[0] / nn;
    nodedir[1] = node[1] / nn;
  }
  if (!circular) {
    double w = angle(nodedir, evec, 1.0, el.e);
    // Periapsis below the reference plane (or, equatorial, clockwise from x about h).
    const double side = equatorial ? (evec[1] * (h[2] > 0 ? 1 : -1)) : evec[2];
    if (side < 0) w = 2 * pi - w;
    el.argp = w;
    double nu = angle(evec, r, el.e, rn);
    if (rv < 0) nu = 2 * pi - nu;
    el.nu = nu;
  } else {
    double u = angle(nodedir, r, 1.0, rn);
    const double side = equatorial ? (r[1] * (h[2] > 0 ? 1 : -1)) : r[2];
    if (side < 0) u = 2 * pi - u;
    el.nu = u;
  }
  return el;
}

SENS_END_NAMESPACE
