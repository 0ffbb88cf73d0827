// Classical orbital elements <-> Cartesian state: hand-checked cases, round trips over orbit
// families, the seed orbit's periapsis, and the refused inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <ostream>
#include <sens/elements.hpp>

#include "engine_test_support.hpp"
#include "sens_test/reference_orbit.hpp"

namespace {

using namespace sens;
using namespace sens::test;

constexpr double mu_earth = sens_test::kMu;
constexpr double deg = std::numbers::pi / 180.0;
constexpr double two_pi = 2.0 * std::numbers::pi;

double norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Difference of two angles, wrapped into (-pi, pi].
double angle_diff(double a, double b) {
  double d = std::fmod(a - b, two_pi);
  if (d > std::numbers::pi) d -= two_pi;
  if (d <= -std::numbers::pi) d += two_pi;
  return d;
}

OrbitalElements elements_deg(double a, double e, double i, double raan, double argp, double nu) {
  return {a, e, i * deg, raan * deg, argp * deg, nu * deg};
}

TEST(Elements, CircularEquatorialByHand) {
  const double r = 7000.0;
  const auto x = elements_to_cartesian(elements_deg(r, 0, 0, 0, 0, 0), mu_earth);
  EXPECT_DOUBLE_EQ(x[0], r);
  EXPECT_EQ(x[1], 0.0);
  EXPECT_EQ(x[2], 0.0);
  EXPECT_EQ(x[3], 0.0);
  EXPECT_DOUBLE_EQ(x[4], std::sqrt(mu_earth / r));
  EXPECT_EQ(x[5], 0.0);
  // A quarter turn along: position (0, r, 0), velocity (-v, 0, 0).
  const auto y = elements_to_cartesian(elements_deg(r, 0, 0, 0, 0, 90), mu_earth);
  EXPECT_NEAR(y[0], 0.0, 1e-12 * r);
  EXPECT_DOUBLE_EQ(y[1], r);
  EXPECT_DOUBLE_EQ(y[3], -std::sqrt(mu_earth / r));
  EXPECT_NEAR(y[4], 0.0, 1e-15);
}

TEST(Elements, CircularPolarByHand) {
  // i = 90 deg, raan = 0, argument of latitude 90 deg: over the north pole, moving along -x.
  const double r = 8000.0;
  const auto x = elements_to_cartesian(elements_deg(r, 0, 90, 0, 0, 90), mu_earth);
  EXPECT_NEAR(x[0], 0.0, 1e-12 * r);
  EXPECT_NEAR(x[1], 0.0, 1e-12 * r);
  EXPECT_DOUBLE_EQ(x[2], r);
  EXPECT_DOUBLE_EQ(x[3], -std::sqrt(mu_earth / r));
  EXPECT_NEAR(x[4], 0.0, 1e-15);
  EXPECT_NEAR(x[5], 0.0, 1e-15);
}

TEST(Elements, SeedOrbitPeriapsis) {
  // The seed's Table 1 orbit at periapsis (nu = 0), sens_test/reference_orbit.hpp.
  const auto& seed = sens_test::seed_orbit;
  const double a = seed.a, e = seed.e;
  const auto x = elements_to_cartesian(sens_test::seed_elements(), mu_earth);
  const double rp = a * (1.0 - e);
  EXPECT_NEAR(norm3(x.data()), rp, 1e-12 * rp);
  const double vp = std::sqrt(mu_earth * (2.0 / rp - 1.0 / a));  // vis-viva
  EXPECT_NEAR(norm3(x.data() + 3), vp, 1e-12 * vp);
  // At periapsis r and v are orthogonal.
  EXPECT_NEAR(x[0] * x[3] + x[1] * x[4] + x[2] * x[5], 0.0, 1e-10 * rp * vp);
  // Height above the equator: r_z = rp sin(argp) sin(i).
  EXPECT_NEAR(x[2], rp * std::sin(seed.argp_deg * deg) * std::sin(seed.i_deg * deg), 1e-12 * rp);
  // The angular momentum's direction: h_z / |h| = cos(i), and the node at raan.
  const double h[3] = {x[1] * x[5] - x[2] * x[4], x[2] * x[3] - x[0] * x[5], x[0] * x[4] - x[1] * x[3]};
  EXPECT_NEAR(h[2] / norm3(h), std::cos(seed.i_deg * deg), 1e-14);
  EXPECT_NEAR(std::atan2(h[0], -h[1]), seed.raan_deg * deg, 1e-14);
  EXPECT_NEAR(norm3(h), std::sqrt(mu_earth * a * (1 - e * e)), 1e-12 * norm3(h));
}

struct Case {
  const char* label;
  OrbitalElements el;
  double angle_tol;  // radians, for argp and nu separately (ill-conditioned when e is tiny)
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.label; }

class ElementsRoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(ElementsRoundTrip, ElementsToCartesianAndBack) {
  const Case& c = GetParam();
  const auto x = elements_to_cartesian(c.el, mu_earth);
  const OrbitalElements back = cartesian_to_elements(x, mu_earth);
  EXPECT_NEAR(back.a, c.el.a, 1e-11 * std::abs(c.el.a));
  EXPECT_NEAR(back.e, c.el.e, 1e-12);
  EXPECT_NEAR(angle_diff(back.i, c.el.i), 0.0, 1e-12);
  EXPECT_NEAR(angle_diff(back.raan, c.el.raan), 0.0, 1e-12);
  EXPECT_NEAR(angle_diff(back.argp, c.el.argp), 0.0, c.angle_tol);
  EXPECT_NEAR(angle_diff(back.nu, c.el.nu), 0.0, c.angle_tol);
  // The argument of latitude argp + nu is well conditioned in every case.
  EXPECT_NEAR(angle_diff(back.argp + back.nu, c.el.argp + c.el.nu), 0.0, 1e-11);
  // Angles come back in [0, 2 pi).
  for (double ang : {back.raan, back.argp, back.nu}) {
    EXPECT_GE(ang, 0.0);
    EXPECT_LT(ang, two_pi);
  }
  // And Cartesian -> elements -> Cartesian reproduces the state.
  const auto x2 = elements_to_cartesian(back, mu_earth);
  const double rs = norm3(x.data()), vs = norm3(x.data() + 3);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(x2[k], x[k], 1e-12 * rs) << k;
  for (int k = 3; k < 6; ++k) EXPECT_NEAR(x2[k], x[k], 1e-12 * vs) << k;
}

INSTANTIATE_TEST_SUITE_P(
    Orbits, ElementsRoundTrip,
    ::testing::Values(Case{"seed_elliptic_inclined", sens_test::seed_elements(), 1e-12},
                      Case{"elliptic_inclined_apoapsis_side", elements_deg(26600, 0.74, 63.4, 300, 270, 200), 1e-12},
                      Case{"hyperbolic", elements_deg(-20000, 1.5, 60, 130, 250, 30), 1e-12},
                      Case{"hyperbolic_inbound", elements_deg(-12000, 2.5, 100, 10, 45, -100), 1e-12},
                      Case{"near_circular", elements_deg(7000, 1e-6, 51.6, 45, 80, 200), 1e-8},
                      Case{"equatorial_prograde", elements_deg(10000, 0.2, 0, 0, 70, 100), 1e-12},
                      Case{"equatorial_retrograde", elements_deg(10000, 0.2, 180, 0, 70, 100), 1e-12},
                      Case{"circular_inclined", elements_deg(42164, 0, 28.5, 75, 0, 310), 1e-12},
                      Case{"circular_equatorial", elements_deg(42164, 0, 0, 0, 0, 123), 1e-12}),
    [](const ::testing::TestParamInfo<Case>& param_info) { return std::string(param_info.param.label); });

TEST(Elements, SingularConventions) {
  // Circular: argp = 0 and nu is the argument of latitude.
  const auto c =
      cartesian_to_elements(elements_to_cartesian(elements_deg(7000, 0, 40, 10, 30, 50), mu_earth), mu_earth);
  EXPECT_EQ(c.argp, 0.0);
  EXPECT_NEAR(c.nu, 80 * deg, 1e-12);
  // Equatorial: raan = 0 and argp is measured from the x axis.
  const auto q =
      cartesian_to_elements(elements_to_cartesian(elements_deg(9000, 0.3, 0, 40, 30, 50), mu_earth), mu_earth);
  EXPECT_EQ(q.raan, 0.0);
  EXPECT_NEAR(q.argp, 70 * deg, 1e-12);
  EXPECT_NEAR(q.nu, 50 * deg, 1e-12);
}

TEST(Elements, RefusedInputs) {
  const double nan_v = std::numeric_limits<double>::quiet_NaN();
  auto to_cart = [](OrbitalElements el, double mu = mu_earth) {
    return [el, mu] { (void)elements_to_cartesian(el, mu); };
  };
  expect_error(to_cart({7000, -0.1, 0, 0, 0, 0}), ErrorKind::invalid_input,
               "eccentricity e must be >= 0, but a value of -0.1 was given");
  expect_error(to_cart({7000, 1.0, 0, 0, 0, 0}), ErrorKind::invalid_input,
               "eccentricity e = 1 (parabolic orbit) is not supported; use Cartesian --state");
  expect_error(to_cart({-7000, 0.5, 0, 0, 0, 0}), ErrorKind::invalid_input,
               "semi-major axis a must be positive for e < 1, but a value of -7000 was given");
  expect_error(to_cart({0, 0.5, 0, 0, 0, 0}), ErrorKind::invalid_input,
               "semi-major axis a must be positive for e < 1, but a value of 0 was given");
  expect_error(to_cart({7000, 1.5, 0, 0, 0, 0}), ErrorKind::invalid_input,
               "semi-major axis a must be negative for a hyperbolic orbit (e > 1), but a value of 7000 was given");
  expect_error(to_cart({7000, 0.1, nan_v, 0, 0, 0}), ErrorKind::invalid_input,
               "element i must be finite, but a value of nan was given");
  expect_error(to_cart({7000, 0.1, 0, 0, 0, 0}, 0.0), ErrorKind::invalid_input,
               "mu must be positive and finite, but a value of 0 was given");
  expect_error(to_cart({7000, 0.1, 0, 0, 0, 0}, -1.0), ErrorKind::invalid_input,
               "mu must be positive and finite, but a value of -1 was given");
  // e = 2: the asymptote is at nu = 120 deg; nu = 150 deg is beyond it.
  const std::string msg = error_message(to_cart({-7000, 2.0, 0, 0, 0, 150 * deg}), ErrorKind::invalid_input);
  EXPECT_EQ(msg.rfind("true anomaly nu = ", 0), 0u) << msg;
  EXPECT_NE(msg.find("lies beyond the asymptote of the hyperbola (e = 2)"), std::string::npos) << msg;

  expect_error(
      [] {
        (void)cartesian_to_elements({0, 0, 0, 1, 0, 0}, mu_earth);
      },
      ErrorKind::invalid_input, "position must not be zero");
  expect_error(
      [] {
        (void)cartesian_to_elements({7000, 0, 0, 1, 0, 0}, mu_earth);
      },
      ErrorKind::invalid_input, "angular momentum is zero (rectilinear motion): elements are undefined");
  expect_error(
      [] {
        (void)cartesian_to_elements({7000, 0, 0, 0, 7, 0}, 0.0);
      },
      ErrorKind::invalid_input, "mu must be positive and finite, but a value of 0 was given");
}

}  // namespace
