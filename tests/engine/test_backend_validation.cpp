// sens::validate_backends (sens/validation.hpp), the comparison behind `sens validate`: which
// backend is the reference, what is compared, rows for backends that fail or cannot run, option
// routing, and what is refused before anything runs.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <sens/backends/dual.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/variational.hpp>
#include <sens/plugin/registry.hpp>
#include <sens/validation.hpp>

#include "engine_test_support.hpp"

namespace {

using namespace sens;
using namespace sens::test;

using Backends = std::vector<std::shared_ptr<const SensitivityBackend>>;

const Registry& registry() {
  static const Registry reg({plugin_dir, bad_plugin_dir});
  return reg;
}
std::shared_ptr<const SensitivityBackend> variational() { return backends::variational::create(); }
std::shared_ptr<const SensitivityBackend> dual() { return backends::dual::create(); }
std::shared_ptr<const SensitivityBackend> hyperdual() { return backends::hyperdual::create(); }
std::shared_ptr<const SensitivityBackend> bad(const std::string& name) {
  return registry().load_backend((bad_plugin_dir / ("sens-backend-" + name + ".so")).string());
}

Problem leo(int order) {
  Problem p;
  p.x0 = {7000, 0, 0, 0, 7.5, 1};
  p.tf = 600;
  p.order = order;
  return p;
}

std::vector<Quantity> q(std::initializer_list<Quantity> l) { return l; }

TEST(BackendValidation, TheReferenceIsTheFirstBackendOfTheHighestOrder) {
  const auto d = registry().load_model("two_body");
  const Backends bs = {dual(), variational(), hyperdual()};
  const ValidationReport r = validate_backends(*d, bs, leo(2));
  EXPECT_EQ(r.model, "two_body");
  EXPECT_EQ(r.order, 2);
  ASSERT_EQ(r.reference, std::optional<std::size_t>(1));
  ASSERT_EQ(r.backends.size(), 3u);
  const auto& du = r.backends[0];
  EXPECT_EQ(du.backend, "dual");
  EXPECT_EQ(du.status, ValidationStatus::ok);
  EXPECT_EQ(du.order, 1);
  EXPECT_EQ(du.compared, q({Quantity::xf, Quantity::stm}));
  // The reference is variational's explicit variational equations: not the arithmetic of dual and
  // hyperdual, so they agree to rounding, not bit for bit; the note says so.
  EXPECT_EQ(du.xf, 0.0);  // the state: the same double operations on every path
  ASSERT_TRUE(du.stm.has_value());
  EXPECT_LT(*du.stm, 1e-14);
  EXPECT_FALSE(du.stt.has_value());
  EXPECT_EQ(du.lineage, "forward-mode propagation");
  EXPECT_EQ(r.backends[1].lineage, "explicit variational equations");
  EXPECT_EQ(r.reference_note,
            "explicit variational equations; no exact backend checked shares its derivative arithmetic");
  EXPECT_GT(du.steps, 0);
  EXPECT_EQ(r.backends[1].status, ValidationStatus::reference);
  EXPECT_EQ(r.backends[2].compared, q({Quantity::xf, Quantity::stm, Quantity::stt}));
  ASSERT_TRUE(r.backends[2].stt.has_value());
  EXPECT_LT(*r.backends[2].stt, 1e-14);
  EXPECT_TRUE(r.pass);
  for (const auto& row : r.backends) EXPECT_TRUE(row.pass) << row.backend;
}

// A reference of the same lineage as the backends it checks agrees with them by construction; the
// note names them, so that "0 difference" is read for what it is.
TEST(BackendValidation, TheNoteNamesTheBackendsThatShareTheReferencesArithmetic) {
  const auto d = registry().load_model("two_body");
  Problem p = leo(2);
  p.options["variational.rhs"] = "directional";
  const Backends bs = {variational(), dual(), hyperdual()};
  const ValidationReport r = validate_backends(*d, bs, p);
  ASSERT_EQ(r.reference, std::optional<std::size_t>(0));
  EXPECT_EQ(r.backends[0].lineage, "forward-mode propagation");
  EXPECT_EQ(r.reference_note,
            "forward-mode propagation; dual, hyperdual share(s) its derivative arithmetic, so agreement there is by "
            "construction");
  EXPECT_EQ(r.backends[1].stm, 0.0);
  EXPECT_EQ(r.backends[2].stt, 0.0);
  EXPECT_EQ(sens::derivative_lineage("my-backend", {}), "");
}

TEST(BackendValidation, AnExactBackendBeyondTheToleranceIsAMismatch) {
  const auto d = registry().load_model("two_body");
  const Backends bs = {variational(), bad("skewed")};
  const ValidationReport r = validate_backends(*d, bs, leo(1));
  EXPECT_EQ(r.backends[1].status, ValidationStatus::mismatch);
  EXPECT_EQ(r.backends[1].beyond_tolerance, q({Quantity::stm}));
  EXPECT_FALSE(r.pass);
  ValidationOptions loose;
  loose.tolerance = 1e-6;
  EXPECT_TRUE(validate_backends(*d, bs, leo(1), loose).pass);
}

TEST(BackendValidation, ABackendThatThrowsIsAFailedRowAndTheOthersRun) {
  const auto d = registry().load_model("two_body");
  const Backends bs = {variational(), bad("defective"), dual()};
  Problem p = leo(1);
  p.options["defect"] = "throw_std";  // routed to defective only
  for (bool skip : {false, true}) {
    ValidationOptions o;
    o.skip_unavailable = skip;
    const ValidationReport r = validate_backends(*d, bs, p, o);
    EXPECT_EQ(r.backends[1].status, ValidationStatus::failed);
    EXPECT_EQ(r.backends[1].message, "backend 'defective' failed: the defective backend threw on purpose");
    EXPECT_EQ(r.backends[1].order, -1);
    EXPECT_TRUE(r.backends[1].compared.empty());
    EXPECT_FALSE(r.backends[1].pass);
    EXPECT_EQ(r.backends[2].status, ValidationStatus::ok);
    EXPECT_FALSE(r.pass);
  }
}

TEST(BackendValidation, DxfDuIsComparedForAControlledModelAndCannotBeMissing) {
  const auto d = registry().load_model("orbit_raising");
  Problem p;
  p.x0 = {1, 0, 0, 1};
  p.u = {0.1};
  p.tf = 1;
  const Backends bs = {variational(), dual(), bad("defective")};
  p.options["defective.defect"] = "no_dxf_du";
  const ValidationReport r = validate_backends(*d, bs, p);
  EXPECT_EQ(r.backends[1].compared, q({Quantity::xf, Quantity::stm, Quantity::dxf_du}));
  ASSERT_TRUE(r.backends[1].dxf_du.has_value());
  EXPECT_LT(*r.backends[1].dxf_du, 1e-14);
  EXPECT_EQ(r.backends[2].status, ValidationStatus::failed);
  EXPECT_EQ(r.backends[2].message,
            "backend 'defective' returned 0 values of dxf_du for model 'orbit_raising' at order 1, but 4 were expected "
            "(4 x 1); the backend is broken");
  EXPECT_FALSE(r.pass);
}

TEST(BackendValidation, ABackendWithoutAnOrderInRange) {
  const auto d = registry().load_model("two_body");
  // `defective` computes orders 0 and 1: at order 2 it runs at 1. A backend of order 0 only
  // cannot take part: refused in a list, unavailable with skip_unavailable.
  class StateOnly final : public SensitivityBackend {
   public:
    StateOnly() : SensitivityBackend({"state_only", "order 0 only", {0}, true, {}}) {}
    Result run(const Dynamics&, const Problem&) const override { return {}; }
  };
  const Backends bs = {variational(), std::make_shared<StateOnly>()};
  expect_error([&] { (void)validate_backends(*d, bs, leo(2)); }, ErrorKind::unsupported,
               "backend 'state_only' computes no order in [1, 2]; it supports order 0");
  ValidationOptions all;
  all.skip_unavailable = true;
  const ValidationReport r = validate_backends(*d, bs, leo(2), all);
  EXPECT_EQ(r.backends[1].status, ValidationStatus::unavailable);
  EXPECT_EQ(r.backends[1].message, "computes no order in [1, 2]; it supports order 0");
  EXPECT_TRUE(r.backends[1].pass);
  EXPECT_TRUE(r.pass);
}

TEST(BackendValidation, OptionsAreRouted) {
  const auto d = registry().load_model("two_body");
  const Backends bs = {variational(), dual()};
  Problem p = leo(1);
  p.options["rhs"] = "explicit";  // variational has it, dual has not
  EXPECT_TRUE(validate_backends(*d, bs, p).pass);
  p.options.clear();
  p.options["variational.rhs"] = "explicit";
  EXPECT_TRUE(validate_backends(*d, bs, p).pass);
  p.options.clear();
  p.options["dual.rhs"] = "explicit";  // qualified: the backend itself refuses it
  const ValidationReport r = validate_backends(*d, bs, p);
  EXPECT_EQ(r.backends[1].status, ValidationStatus::failed);
  EXPECT_EQ(r.backends[1].message, "backend 'dual' has no option 'rhs'; its options are: (none)");
  p.options.clear();
  p.options["bogus"] = "1";
  expect_error([&] { (void)validate_backends(*d, bs, p); }, ErrorKind::not_found,
               "option 'bogus': none of the backends variational,dual has this option (use BACKEND.KEY=VALUE for one "
               "backend)");
}

TEST(BackendValidation, WhatIsRefusedBeforeAnythingRuns) {
  const auto d = registry().load_model("two_body");
  const Backends bs = {variational()};
  expect_error([&] { (void)validate_backends(*d, Backends{}, leo(1)); }, ErrorKind::invalid_input,
               "no backends to validate");
  expect_error([&] { (void)validate_backends(*d, bs, leo(0)); }, ErrorKind::invalid_input,
               "validation compares orders 1 or 2, but order 0 was asked for");
  ValidationOptions zero;
  zero.tolerance = 0;
  expect_error([&] { (void)validate_backends(*d, bs, leo(1), zero); }, ErrorKind::invalid_input,
               "the tolerance must be a positive finite number, but 0 was given");
  ValidationOptions negative_rounding;
  negative_rounding.rounding_per_step = -1;
  expect_error([&] { (void)validate_backends(*d, bs, leo(1), negative_rounding); }, ErrorKind::invalid_input,
               "the rounding per step must be a finite number >= 0, but -1 was given");
  Problem short_state = leo(1);
  short_state.x0.pop_back();
  expect_error([&] { (void)validate_backends(*d, bs, short_state); }, ErrorKind::invalid_input,
               "model 'two_body' has a state of 6 components, but 5 were given");
}

TEST(BackendValidation, CancellationIsPassedOn) {
  struct Stop final : Monitor {
    bool progress(double, double, double, long) override { return false; }
  } stop;
  const auto d = registry().load_model("two_body");
  Problem p = leo(1);
  p.tf = 1e6;
  p.monitor = &stop;
  const Backends bs = {variational(), dual()};
  EXPECT_EQ(error_message([&] { (void)validate_backends(*d, bs, p); }, ErrorKind::cancelled).rfind("variational: ", 0),
            0u);
}

}  // namespace
