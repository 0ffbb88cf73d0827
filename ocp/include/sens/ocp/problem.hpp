// sens ocp: an optimal control problem in the form the flipped Radau transcription takes
// (dual-number paper Eq. 1-5): minimise
//
//     J = Phi(x(tf), tf) + integral_{t0}^{tf} y_L(x, u) dt
//
// subject to dx/dt = f(x, u) (a sens::Dynamics), box bounds on the states, the controls and the
// final time, boundary boxes on x(t0) and x(tf) (equal bounds fix a component), and path
// constraints lo <= y_k(x, u) <= hi on model outputs (Dynamics::outputs, e.g. the shuttle's heating
// rate). The integrand y_L, when used, is also a model output. The dynamics are autonomous in the
// transcription: t is passed to the model, but its dependence on tf is not differentiated (the
// paper's Eq. 33 assumption; both of its problems are autonomous).
#pragma once

#include <complex>
#include <functional>
#include <limits>
#include <memory>
#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace ocp {

// The Mayer term Phi(xf, tf), for the three scalars the transcription needs: double (values),
// complex (the complex-step checks) and HyperDual<SENS_MAX_WIDTH> (gradient and Hessian). Use
// make_mayer() with one generic lambda, so the term is written once.
using MayerHyperDual = HyperDual<SENS_MAX_WIDTH>;
class MayerTerm {
 public:
  virtual ~MayerTerm() = default;
  [[nodiscard]] virtual double eval(const double* xf, double tf) const = 0;
  [[nodiscard]] virtual std::complex<double> eval(const std::complex<double>* xf, std::complex<double> tf) const = 0;
  [[nodiscard]] virtual MayerHyperDual eval(const MayerHyperDual* xf, MayerHyperDual tf) const = 0;
};

template <class F>
class MayerFunction final : public MayerTerm {
 public:
  explicit MayerFunction(F f) : m_f(std::move(f)) {}
  double eval(const double* xf, double tf) const override { return m_f(xf, tf); }
  std::complex<double> eval(const std::complex<double>* xf, std::complex<double> tf) const override {
    return m_f(xf, tf);
  }
  MayerHyperDual eval(const MayerHyperDual* xf, MayerHyperDual tf) const override { return m_f(xf, tf); }

 private:
  F m_f;
};

// f(const T* xf, T tf) -> T, generic in T.
template <class F>
std::shared_ptr<const MayerTerm> make_mayer(F f) {
  return std::make_shared<MayerFunction<F>>(std::move(f));
}

struct PathConstraint {
  int output = 0;  // index into Dynamics::outputs
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
};

// A first guess, as functions of the normalised time s = (t - t0) / (tf - t0) in [0, 1].
struct InitialGuess {
  std::function<void(double s, double* x)> state;
  std::function<void(double s, double* u)> control;
  double tf = 1.0;
};

struct OcpProblem {
  std::string name;
  std::shared_ptr<const Dynamics> dynamics;
  std::vector<double> params;        // the model's parameter values (parameter_specs() order); empty: the defaults
  std::vector<double> x_lo, x_hi;    // state box, every node
  std::vector<double> u_lo, u_hi;    // control box, every collocation node
  std::vector<double> x0_lo, x0_hi;  // initial state box (equal bounds: fixed)
  std::vector<double> xf_lo, xf_hi;  // final state box
  double t0 = 0.0;
  double tf_lo = 1.0, tf_hi = 1.0;  // equal: fixed final time (no tf variable)
  std::vector<PathConstraint> path;
  std::shared_ptr<const MayerTerm> mayer;  // may be null when lagrange_output >= 0
  int lagrange_output = -1;                // output index of the running cost, -1: none
  InitialGuess guess;                      // the documented cold start
  // Optional typical magnitudes for the automatic scaling (see docs/ocp.md); an entry <= 0 or an
  // empty vector means "derive it from the bounds".
  std::vector<double> x_typical, u_typical;
  // The objective as reported to a person (the shuttle: final latitude in degrees; orbit raising:
  // final specific energy), from the final state and time; empty: the cost J itself.
  std::function<double(const double* xf, double tf)> report;
  std::string report_name = "cost";
  std::vector<std::string> state_names, control_names;  // for output (may be empty)

  [[nodiscard]] bool free_final_time() const { return tf_hi > tf_lo; }
};

// Checks sizes and bounds; throws Error(invalid_input) naming what is wrong.
void validate(const OcpProblem& p);

}  // namespace ocp
SENS_END_NAMESPACE
