#include "rk4.hpp"

#include <cstddef>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <vector>

namespace sdk_test::rk4 {
namespace {

class Rk4 final : public sens::SensitivityBackend {
 public:
  Rk4()
      : SensitivityBackend({.name = rk4::name,
                            .description = rk4::description,
                            .orders = {0},
                            .exact = false,
                            .options = {{"steps", "1000", "number of equal steps"}}}) {}

 private:
  sens::Result run(const sens::Dynamics& d, const sens::Problem& p) const override {
    const sens::OptionValues options(*this, p.options);
    const long steps = options.integer("steps", 1, 100000000);
    const std::size_t n = p.x0.size();
    const double h = (p.tf - p.t0) / static_cast<double>(steps);
    std::vector<double> x = p.x0, k1(n), k2(n), k3(n), k4(n), y(n);
    const auto f = [&](double t, const std::vector<double>& at, std::vector<double>& out) {
      d.rhs(t, at.data(), p.u.data(), p.params.data(), out.data());
    };
    const auto offset = [&](const std::vector<double>& k, double c) {
      for (std::size_t i = 0; i < n; ++i) y[i] = x[i] + c * h * k[i];
      return y;
    };
    for (long s = 0; s < steps; ++s) {
      const double t = p.t0 + static_cast<double>(s) * h;
      f(t, x, k1);
      f(t + 0.5 * h, offset(k1, 0.5), k2);
      f(t + 0.5 * h, offset(k2, 0.5), k3);
      f(t + h, offset(k3, 1.0), k4);
      for (std::size_t i = 0; i < n; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    sens::Result r;
    r.n = d.state_dim();
    r.m = d.control_dim();
    r.order = 0;
    r.t0 = p.t0;
    r.tf = p.tf;
    r.xf = x;
    r.steps = steps;
    r.rhs_evaluations = 4 * steps;
    return r;
  }
};

}  // namespace

std::unique_ptr<sens::SensitivityBackend> create() { return std::make_unique<Rk4>(); }

}  // namespace sdk_test::rk4
