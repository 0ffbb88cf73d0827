// sens::propagate_batch (batch.hpp): a batch gives, row for row and bit for bit, what
// single sens::propagate calls with the same backend give; a row that fails numerically carries its
// status and message while the others succeed; a bad row is refused with its index before any
// work; the thread count does not change a bit; progress is reported and cancellation leaves rows
// cancelled; a backend that throws in one row is named with that row.
#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <sens/backend.hpp>
#include <sens/backends/dual.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/batch.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "sens_test/owned_backend.hpp"
#include "sens_test/reference_orbit.hpp"

namespace {

using namespace sens;

const sens::Dynamics& two_body() {
  static const sens::Dynamics& d = sens_in_tree::model("two_body");
  return d;
}

const sens_test::OwnedBackend dual{backends::dual::create()};
const sens_test::OwnedBackend hyperdual{backends::hyperdual::create()};

// The seed orbit's periapsis state, perturbed row by row by a deterministic pattern of up to 1 km
// and 1 m/s (different in every component and every row), propagated for `revolutions`.
std::vector<Problem> perturbed_seed_orbits(std::size_t rows, double revolutions, int order) {
  const std::vector<double> x0 = sens_test::seed_state();
  std::vector<Problem> out(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    Problem& p = out[i];
    p.x0 = x0;
    for (std::size_t k = 0; k < 6; ++k) {
      const double scale = k < 3 ? 1.0 : 1e-3;  // km, km/s
      p.x0[k] += scale * std::sin(1.0 + static_cast<double>(7 * i + 3 * k) * 0.37);
    }
    p.t0 = 0.0;
    p.tf = revolutions * sens_test::seed_period();
    p.order = order;
  }
  return out;
}

void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b, const std::string& what,
                      std::size_t row) {
  ASSERT_EQ(a.size(), b.size()) << what << " of row " << row;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) {
      ADD_FAILURE() << what << "[" << k << "] of row " << row << ": " << a[k] << " in the batch, " << b[k] << " alone";
      return;
    }
  }
}

// Everything but the timing.
void expect_same_result(const Result& batch, const Result& single, std::size_t row) {
  EXPECT_EQ(batch.status, single.status) << "row " << row;
  EXPECT_EQ(batch.message, single.message) << "row " << row;
  EXPECT_EQ(std::bit_cast<std::uint64_t>(batch.t_end), std::bit_cast<std::uint64_t>(single.t_end)) << "row " << row;
  EXPECT_EQ(batch.n, single.n);
  EXPECT_EQ(batch.order, single.order);
  EXPECT_EQ(batch.steps, single.steps) << "row " << row;
  EXPECT_EQ(batch.rejected_steps, single.rejected_steps) << "row " << row;
  EXPECT_EQ(batch.rhs_evaluations, single.rhs_evaluations) << "row " << row;
  expect_same_bits(batch.xf, single.xf, "xf", row);
  expect_same_bits(batch.stm, single.stm, "stm", row);
  expect_same_bits(batch.stt, single.stt, "stt", row);
  expect_same_bits(batch.dxf_du, single.dxf_du, "dxf_du", row);
}

void expect_batch_equals_singles(const SensitivityBackend& b, const std::vector<Problem>& problems, int threads) {
  BatchOptions options;
  options.threads = threads;
  const std::vector<Result> batch = propagate_batch(two_body(), b, problems, options);
  ASSERT_EQ(batch.size(), problems.size());
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const Result single = propagate(two_body(), b, problems[i]);
    ASSERT_TRUE(single.ok()) << single.message;
    expect_same_result(batch[i], single, i);
    if (::testing::Test::HasFailure()) return;  // one row's report is enough
  }
}

TEST(Batch, ThousandRowsOneRevolutionDualEqualSingleCallsBitForBit) {
  expect_batch_equals_singles(dual, perturbed_seed_orbits(1000, 1.0, 1), 0);
}

TEST(Batch, TenRevolutionsDualEqualSingleCallsBitForBit) {
  expect_batch_equals_singles(dual, perturbed_seed_orbits(100, 10.0, 1), 2);
}

TEST(Batch, TenRevolutionsHyperdualOrderTwoEqualSingleCallsBitForBit) {
  expect_batch_equals_singles(hyperdual, perturbed_seed_orbits(12, 10.0, 2), 2);
}

TEST(Batch, RowsDoNotDependOnTheirNeighboursOrTheThreadCount) {
  const auto problems = perturbed_seed_orbits(40, 1.0, 2);
  BatchOptions one, many;
  one.threads = 1;
  many.threads = 5;  // more threads than cores: rows interleave differently
  const auto a = propagate_batch(two_body(), hyperdual, problems, one);
  const auto b = propagate_batch(two_body(), hyperdual, problems, many);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) expect_same_result(a[i], b[i], i);
  // The rows differ from each other (the test would pass trivially on a batch of copies).
  EXPECT_NE(a[0].xf, a[1].xf);
}

TEST(Batch, FailingRowsCarryTheirStatusAndTheOthersSucceed) {
  auto problems = perturbed_seed_orbits(9, 1.0, 1);
  problems[2].x0 = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // at the origin: mu / r^3 is not finite
  problems[6].integrator.max_steps = 5;             // a revolution needs hundreds of steps
  const auto results = propagate_batch(two_body(), dual, problems);
  ASSERT_EQ(results.size(), 9u);
  EXPECT_EQ(results[2].status, IntegrationStatus::non_finite) << results[2].message;
  EXPECT_NE(results[2].message.find("non-finite"), std::string::npos) << results[2].message;
  EXPECT_EQ(results[6].status, IntegrationStatus::too_many_steps) << results[6].message;
  EXPECT_NE(results[6].message.find("too many steps"), std::string::npos) << results[6].message;
  for (std::size_t i : {2u, 6u}) {  // the same failure as a single call reports
    const Result single = propagate(two_body(), dual, problems[i]);
    EXPECT_EQ(results[i].status, single.status);
    EXPECT_EQ(results[i].message, single.message);
  }
  for (std::size_t i = 0; i < 9; ++i) {
    if (i == 2 || i == 6) continue;
    EXPECT_TRUE(results[i].ok()) << "row " << i << ": " << results[i].message;
    EXPECT_EQ(results[i].xf, propagate(two_body(), dual, problems[i]).xf) << "row " << i;
  }
}

// A backend that counts its runs and delegates to `dual`; it throws a std::runtime_error for a row
// whose x0[0] is exactly `poison`.
class Counting final : public SensitivityBackend {
 public:
  explicit Counting(double poison = std::numeric_limits<double>::quiet_NaN())
      : SensitivityBackend({"counting", "dual, counted", {1}, true, {}}), m_poison(poison) {}
  mutable std::atomic<int> runs{0};

 protected:
  Result run(const Dynamics& d, const Problem& p) const override {
    ++runs;
    if (p.x0[0] == m_poison) throw std::runtime_error("poisoned row");
    Problem q = p;
    q.monitor = nullptr;
    return propagate(d, dual, q);
  }

 private:
  double m_poison;
};

TEST(Batch, BadRowsAreRefusedWithTheirIndexBeforeAnyWork) {
  const Counting counting;
  auto problems = perturbed_seed_orbits(30, 1.0, 1);
  problems[17].x0[4] = std::numeric_limits<double>::quiet_NaN();
  try {
    (void)propagate_batch(two_body(), counting, problems);
    FAIL() << "a NaN in row 17 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
    EXPECT_EQ(std::string(e.what()).rfind("batch row 17: ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("nan"), std::string::npos) << e.what();
  }
  problems = perturbed_seed_orbits(30, 1.0, 1);
  problems[29].x0.resize(5);
  try {
    (void)propagate_batch(two_body(), counting, problems);
    FAIL() << "a state of 5 components in row 29 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
    EXPECT_EQ(std::string(e.what()).rfind("batch row 29: ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find('5'), std::string::npos) << e.what();
  }
  EXPECT_EQ(counting.runs.load(), 0) << "propagations ran before the bad row was found";
  // The same backend does run a good batch (the counter counts).
  (void)propagate_batch(two_body(), counting, perturbed_seed_orbits(3, 0.01, 1));
  EXPECT_EQ(counting.runs.load(), 3);
}

TEST(Batch, NegativeThreadCountIsRefused) {
  BatchOptions o;
  o.threads = -2;
  try {
    (void)propagate_batch(two_body(), dual, perturbed_seed_orbits(2, 0.1, 1), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "batch: threads = -2; expected 0 (all cores) or more");
  }
}

TEST(Batch, EmptyBatchGivesNoResults) { EXPECT_TRUE(propagate_batch(two_body(), dual, {}).empty()); }

TEST(Batch, ABackendThrowingInOneRowIsNamedWithTheRow) {
  auto problems = perturbed_seed_orbits(20, 0.2, 1);
  const Counting counting(problems[11].x0[0]);
  try {
    (void)propagate_batch(two_body(), counting, problems);
    FAIL() << "the backend's exception was swallowed";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::plugin);
    EXPECT_STREQ(e.what(), "batch row 11: backend 'counting' failed: poisoned row");
  }
}

TEST(Batch, ProgressIsReportedUpToTheTotal) {
  const auto problems = perturbed_seed_orbits(60, 1.0, 1);
  std::vector<std::size_t> seen;
  BatchOptions o;
  o.threads = 2;
  o.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 60u);
    seen.push_back(done);
    return true;
  };
  const auto results = propagate_batch(two_body(), dual, problems, o);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 60u);
  for (std::size_t k = 1; k < seen.size(); ++k) EXPECT_LE(seen[k - 1], seen[k]);
  for (const auto& r : results) EXPECT_TRUE(r.ok()) << r.message;
}

TEST(Batch, CancellationLeavesRowsCancelledAndTheFinishedOnesIntact) {
  const auto problems = perturbed_seed_orbits(200, 1.0, 1);
  int calls = 0;
  BatchOptions o;
  o.threads = 2;
  o.progress = [&](std::size_t, std::size_t) {
    ++calls;
    return false;  // the first report (made as the workers start) cancels
  };
  const auto results = propagate_batch(two_body(), dual, problems, o);
  ASSERT_EQ(results.size(), 200u);
  std::size_t cancelled = 0, succeeded = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const Result& r = results[i];
    if (r.status == IntegrationStatus::cancelled) {
      ++cancelled;
      EXPECT_FALSE(r.message.empty());
    } else {
      ASSERT_TRUE(r.ok()) << "row " << i << ": " << r.message;
      ++succeeded;
      expect_same_result(r, propagate(two_body(), dual, problems[i]), i);
    }
  }
  EXPECT_EQ(calls, 1) << "progress was called again after it cancelled";
  EXPECT_EQ(cancelled + succeeded, 200u);
  EXPECT_GT(cancelled, 100u) << "the batch went on after it was cancelled";
}

TEST(Batch, AProgressCallbackThatThrowsStopsTheBatchAndIsRethrown) {
  const Counting counting;
  BatchOptions o;
  o.threads = 1;
  o.progress = [](std::size_t, std::size_t) -> bool { throw std::runtime_error("callback failed"); };
  try {
    (void)propagate_batch(two_body(), counting, perturbed_seed_orbits(500, 1.0, 1), o);
    FAIL() << "the callback's exception was swallowed";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "callback failed");
  }
  EXPECT_LT(counting.runs.load(), 500) << "the batch ran to the end after its callback threw";
}

TEST(Batch, AMonitorInARowIsRefused) {
  struct Silent final : Monitor {
    bool progress(double, double, double, long) override { return true; }
  } monitor;
  auto problems = perturbed_seed_orbits(4, 0.1, 1);
  problems[3].monitor = &monitor;
  try {
    (void)propagate_batch(two_body(), dual, problems);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("batch row 3: Problem::monitor must be null", 0), 0u) << e.what();
  }
}

}  // namespace
