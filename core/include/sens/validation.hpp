// sens: cross-validating backends (what `sens validate` computes; the CLI only formats it).
//
// Every exact backend differentiates the same discrete map (docs/architecture.md), so on one
// problem they must agree to rounding; the approximations (finite differences, complex step) are
// measured against them. validate_backends() runs each backend on the problem at the highest
// order it computes up to Problem::order, picks the reference, and compares every other result
// with it, quantity by quantity, with the metric of compare.hpp:
//
//   d(a, ref) = max_i |a_i - ref_i| / max_i |ref_i|      (xf, STM, STT and dxf/du separately)
//
//   auto report = sens::validate_backends(*model, backends, problem, {.tolerance = 1e-10});
//   for (const auto& row : report.backends) ... row.status, row.stm, row.message ...
//
// The reference is the first backend, in the order given, that ran successfully at the highest
// order any backend ran at (the highest order asked for when one of them computes it). A quantity
// is compared only where both the backend and the reference computed it: xf always, the STM and
// (for a model with controls) dxf/du at order >= 1, the STT at order 2; BackendValidation::
// compared lists them. sens::propagate guarantees the sizes, so a backend that returns no dxf/du
// for a controlled model fails there instead of passing unnoticed.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <sens/backend.hpp>
#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE

enum class Quantity { xf, stm, stt, dxf_du };
[[nodiscard]] const char* to_string(Quantity q) noexcept;  // "xf", "stm", "stt", "dxf_du"

enum class ValidationStatus {
  reference,      // the row every other one is compared with
  ok,             // exact, every compared quantity within the tolerance
  mismatch,       // exact, some compared quantity beyond the tolerance
  approximation,  // not exact: its differences are reported, not checked
  unavailable,    // cannot run here: a device error (no GPU), or no order in [1, Problem::order]
  failed,         // it threw: the message says what
};
[[nodiscard]] const char* to_string(ValidationStatus s) noexcept;  // "reference", "ok", "MISMATCH", ...

struct ValidationOptions {
  // Largest accepted max relative difference of an exact backend, for each compared quantity
  // (> 0, finite).
  double tolerance = 1e-12;
  // true: an exact backend also passes within the rounding bound of the run, when that is larger
  // than the tolerance: rounding_per_step * DBL_EPSILON * (the reference's accepted steps).
  // Exact backends differentiate the same discrete map and differ only by rounding, which every
  // step commits anew (a few eps in every STM / STT entry, relative: the stage combinations and
  // the product of the step maps) and which adds up over the steps; 16 eps per step covers the
  // differences measured on the seed orbit after 100 revolutions (14220 steps: parallel against
  // dual 7.9e-12 = 2.5 eps/step on the STM, 1.5e-11 = 4.6 eps/step on the STT; docs/integrators.md).
  // false: the bare tolerance.
  bool rounding_bound = true;
  double rounding_per_step = 16.0;
  // true (`--backends all`): a backend that cannot run here is a row marked unavailable and does
  // not fail the report. false (an explicit list): a backend that computes no order in
  // [1, Problem::order] is an Error(unsupported) before anything runs, and one that reports a
  // device error at run time fails the report.
  bool skip_unavailable = false;
};

struct BackendValidation {
  std::string backend;
  bool exact = true;
  ValidationStatus status = ValidationStatus::failed;
  int order = -1;        // the order it ran at (-1: it did not run)
  double seconds = 0.0;  // Result::seconds
  long steps = 0;
  // Max relative difference from the reference, for the quantities in `compared` (0 for the
  // reference itself); empty otherwise.
  std::optional<double> xf, stm, stt, dxf_du;
  std::vector<Quantity> compared;
  std::vector<Quantity> beyond_tolerance;  // exact backends only: what made it a mismatch
  std::string message;                     // why it is unavailable or failed
  // How its derivatives are computed, for the in-tree backends (derivative_lineage); two exact
  // backends of one lineage run the same derivative arithmetic, so their agreement is by
  // construction and proves nothing about that shared code. Empty for a backend sens does not know.
  std::string lineage;
  // Whether this row lets the report pass: ok, reference, approximation, and unavailable with
  // skip_unavailable.
  bool pass = false;
};

struct ValidationReport {
  std::string model;
  int order = 1;  // Problem::order, the highest order asked for
  double tolerance = 0.0;
  double rounding_bound = 0.0;           // rounding_per_step * eps * the reference's steps (0: not used)
  double limit = 0.0;                    // what exact backends were checked against: max(tolerance, rounding_bound)
  std::optional<std::size_t> reference;  // index into backends; empty when none ran
  // Why the reference is worth comparing with: its lineage, and the exact backends that share it
  // (their agreement with it is by construction) or that none does.
  std::string reference_note;
  std::vector<BackendValidation> backends;
  bool pass = false;  // every row passes and there is a reference
};

// The lineage of an in-tree backend with its options (BackendValidation::lineage): "explicit
// variational equations" (variational, rhs=explicit, the default), "forward-mode propagation"
// (dual, hyperdual, variational rhs=directional), "composed per-step maps" (parallel, cuda),
// "finite differences", "complex step"; empty for any other backend.
[[nodiscard]] std::string derivative_lineage(std::string_view backend,
                                             const std::map<std::string, std::string>& options);

// Runs and compares the backends (in this order; they may repeat) on `problem` (order 1 or 2).
// problem.options are routed: KEY=VALUE goes to every backend that declares option KEY,
// BACKEND.KEY=VALUE to the backends named BACKEND only (an unknown KEY there is that backend's
// error); a KEY that no backend declares is an Error(not_found).
//
// Throws, before anything runs, for what no backend could fix: an empty list, an order other than
// 1 or 2, a tolerance that is not positive and finite, a problem the engine refuses (sens::validate:
// sizes, finiteness, parameter ranges, tolerances), an option nobody declares, and (without
// skip_unavailable) a backend that computes no order in [1, order]. Error(cancelled) from
// Problem::monitor is passed on. Anything else a backend throws makes its row `failed` and the
// others still run.
[[nodiscard]] ValidationReport validate_backends(const Dynamics& dynamics,
                                                 std::span<const std::shared_ptr<const SensitivityBackend>> backends,
                                                 const Problem& problem, const ValidationOptions& options = {});

SENS_END_NAMESPACE
