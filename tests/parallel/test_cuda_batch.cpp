// The GPU batch of the `cuda` backend: one whole trajectory per GPU thread.
//
// Without a device (here and in CI): NVRTC compiles the batch kernel of every model for sm_90; the
// kernel's worker (kernels/batch_kernel.hpp, the code each GPU thread runs) runs on the CPU over
// the rows as the host packs them, and the results as the host assembles them equal `dual` /
// `hyperdual` bit for bit, failing rows included, also with several workers sharing one counter;
// the rules for what the GPU batch takes, the chunk sizes, and the fallback without a device.
// On a device: the GPU batch against `dual` / `hyperdual` row by row (max relative difference
// printed, bound asserted, same step counts) at orders 1 and 2 on every model, failing rows, a
// batch of many chunks, and a batch of many trajectories per thread.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <sens/backends/cuda.hpp>
#include <sens/backends/cuda_batch.hpp>
#include <sens/batch.hpp>
#include <sens/integrator/methods.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/cr3bp.hpp>
#include <sens/models/orbit_raising.hpp>
#include <sens/models/shuttle_reentry.hpp>
#include <sens/models/two_body.hpp>
#include <sens/models/two_body_j2.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "batch_kernel.hpp"
#include "cuda_cases.hpp"
#include "group_kernel.hpp"
#include "sens_test/forwarding_dynamics.hpp"
#include "sens_test/owned_backend.hpp"
#include "sens_test/test_model.hpp"

namespace {

using namespace sens_test;
namespace batch = sens::backends::cuda::batch;

// ptxas's resource lines for the kernel entry (registers, stack frame, spills), not the warnings.
std::string resource_lines(const std::string& log) {
  std::string out, line;
  std::istringstream in(log);
  bool entry = false;
  while (std::getline(in, line)) {
    if (line.find("Function properties for") != std::string::npos) entry = line.find("sens_batch") != std::string::npos;
    const bool resources =
        line.find("registers") != std::string::npos || (entry && line.find("stack frame") != std::string::npos);
    if (resources) out += "\n    " + line;
  }
  return out;
}

// NVRTC compiles the batch kernel for sm_90, without a device, and prints ptxas's resource usage:
// every model at order 1 and two_body at order 2 (an order-2 compile takes a minute of ptxas;
// cuda_cases.hpp).
TEST(CudaBatchNvrtc, CompilesTheBatchKernelOfEveryModelForSm90WithoutADevice) {
  compile_every_model_for_sm90(sens::backends::cuda::compile_batch_only,
                               [](const Case& c, int order, long size, const std::string& log) {
                                 std::cout << "[ nvrtc batch ] " << c.name << " order " << order << ": cubin " << size
                                           << " bytes" << resource_lines(log) << "\n";
                               });
}

// The batch kernel for Verner 9(8) (SENS_CUDA_METHOD 1): another source than RK8(7)13M's, and it
// compiles (two_body, order 1; the other models and orders with SENS_TEST_NVRTC_ALL=1).
TEST(CudaBatchNvrtc, CompilesTheVerner98BatchKernel) {
  for (const auto& c : all_cases()) {
    const std::string src = sens::backends::cuda::batch_kernel_source(*c.dynamics, 1, sens::Method::verner98);
    EXPECT_NE(src.find("#define SENS_CUDA_METHOD 1"), std::string::npos) << c.name;
    EXPECT_NE(src, sens::backends::cuda::batch_kernel_source(*c.dynamics, 1)) << c.name;
  }
  compile_every_model_for_sm90(
      sens::backends::cuda::compile_batch_only,
      [](const Case& c, int order, long size, const std::string& log) {
        std::cout << "[ nvrtc batch verner98 ] " << c.name << " order " << order << ": cubin " << size << " bytes"
                  << resource_lines(log) << "\n";
      },
      sens::Method::verner98);
}

// The thread kernel (batch_kernel=thread, one trajectory per thread), a module of its own: two_body
// at order 1 (its order-2 compile takes 40 s of ptxas; the device scripts compile it).
TEST(CudaBatchNvrtc, CompilesTheThreadBatchKernel) {
  const Case c = all_cases()[0];
  for (int order : {1}) {
    std::string log;
    const long size = sens::backends::cuda::compile_thread_batch_only(*c.dynamics, order, 90, &log, true);
    EXPECT_GT(size, 0);
    std::cout << "[ nvrtc thread batch ] " << c.name << " order " << order << ": cubin " << size << " bytes"
              << resource_lines(log) << "\n";
  }
}

// With SENS_CUDA_PRECOMPILE=<arch>, fills the module cache ($SENS_CACHE_DIR) with the group batch
// kernel's modules (and the thread kernel's with SENS_CUDA_PRECOMPILE_THREAD=1), as the device
// scripts do (cuda_cases.hpp).
TEST(CudaBatchNvrtc, PopulateCacheWhenAsked) {
  const char* arch = std::getenv("SENS_CUDA_PRECOMPILE");
  if (arch == nullptr) GTEST_SKIP() << "set SENS_CUDA_PRECOMPILE=90 to fill the module cache";
  populate_module_cache(sens::backends::cuda::compile_batch_only, arch);
  if (std::getenv("SENS_CUDA_PRECOMPILE_THREAD") != nullptr)  // the thread kernel's modules too
    populate_module_cache(sens::backends::cuda::compile_thread_batch_only, arch);
}

// `count` rows around the case's initial state (1e-4 relative on each component, a different
// fraction of the case's time of flight on some), parameters resolved, at `order`.
std::vector<sens::Problem> perturbed_rows(const Case& c, int order, int count, double tol = 1e-13, unsigned seed = 12) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<sens::Problem> rows;
  for (int k = 0; k < count; ++k) {
    sens::Problem p = problem_for(c, order, tol);
    p.params = sens::default_parameters(*c.dynamics);
    if (k > 0)
      for (double& x : p.x0) x *= 1.0 + 1e-4 * g(rng);
    if (k % 3 == 2) p.tf *= 0.5 + 0.25 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    rows.push_back(p);
  }
  return rows;
}

// The reference of row p: `dual` (order 1) or `hyperdual` (order 2) on the CPU.
// `dual` (order 1) or `hyperdual` (order 2) on a row, without the row's `cuda` options.
sens::Result cpu_reference(const Case& c, const sens::Problem& p) {
  sens::Problem q = p;
  q.options.clear();
  return sens::propagate(*c.dynamics, forward_mode_backend(p.order), q);
}

// Which of the two batch kernels' workers the CPU runs: one thread per trajectory (BatchWorker) or
// a group of lanes per trajectory (GroupWorker, its lanes played in turn by one CPU thread).
enum class Kernel { thread, group };

// The batch kernel's worker run on the CPU over the packed rows, by `threads` workers sharing one
// counter (the device's atomicAdd), and the results assembled as run_batch does. T: the tableau of
// the rows' integration method (the device compiles it into the module).
template <class Model, int ORDER, class T>
std::vector<sens::Result> emulate(const sens::Dynamics& d, const std::vector<sens::Problem>& rows, int threads,
                                  Kernel kernel) {
  constexpr int n = Model::state_dim, w = n + Model::control_dim;
  using Worker = sens::cuda_kernels::BatchWorker<Model, n, w, ORDER, T>;
  using Group = sens::cuda_kernels::GroupWorker<Model, n, w, ORDER, T>;
  const std::size_t count = rows.size();
  const int rd = batch::row_doubles(d), od = batch::out_doubles(d, ORDER);
  std::vector<double> in(count * rd), out(count * od, std::numeric_limits<double>::quiet_NaN());
  std::vector<sens::IntegratorOptions> opts(count);
  std::vector<sens::IntegrationStats> stats(count);
  // In two pieces, as two chunks would be packed.
  batch::pack_rows(d, rows, 0, count / 2, in.data(), opts.data());
  batch::pack_rows(d, rows, count / 2, count - count / 2, in.data() + (count / 2) * rd, opts.data() + count / 2);
  std::atomic<unsigned long long> next{0};
  sens::cuda_kernels::BatchArgs a{};
  a.count = static_cast<long long>(count);
  a.row_doubles = rd;
  a.rows = in.data();
  a.options = opts.data();
  a.out = out.data();
  a.stats = stats.data();
  auto work = [&] {
    auto take = [&] { return static_cast<long long>(next.fetch_add(1)); };
    if (kernel == Kernel::thread) {
      auto worker = std::make_unique<Worker>();  // tens of KB at order 2: not on the stack
      worker->run(a, take);
    } else {
      std::vector<typename Group::S> shared(static_cast<std::size_t>(Group::WS));  // the group's shared memory
      auto group = std::make_unique<Group>();
      group->work = shared.data();
      group->run(a, take);
    }
  };
  std::vector<std::jthread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  pool.clear();
  std::vector<sens::Result> results;
  for (std::size_t i = 0; i < count; ++i) results.push_back(batch::assemble(d, rows[i], &out[i * od], stats[i]));
  return results;
}

std::vector<sens::Result> emulate_case(const Case& c, const std::vector<sens::Problem>& rows, int threads,
                                       Kernel kernel = Kernel::thread) {
  using namespace sens::models;
  const int order = rows.front().order;
  auto go = [&]<class M>(M*) {
    return sens::with_tableau(rows.front().integrator.method, [&](auto tab) {
      using T = decltype(tab);
      return order == 1 ? emulate<M, 1, T>(*c.dynamics, rows, threads, kernel)
                        : emulate<M, 2, T>(*c.dynamics, rows, threads, kernel);
    });
  };
  if (c.name == "two_body") return go(static_cast<TwoBody*>(nullptr));
  if (c.name == "two_body_j2") return go(static_cast<TwoBodyJ2*>(nullptr));
  if (c.name == "cr3bp") return go(static_cast<Cr3bp*>(nullptr));
  if (c.name == "orbit_raising") return go(static_cast<OrbitRaising*>(nullptr));
  if (c.name == "shuttle_reentry") return go(static_cast<ShuttleReentry*>(nullptr));
  ADD_FAILURE() << "no model type for case " << c.name;
  return {};
}

// The message after the backend's name ("dual: ..." and "cuda: ..." say the same thing).
std::string after_backend(const std::string& m) {
  const auto colon = m.find(": ");
  return colon == std::string::npos ? m : m.substr(colon + 2);
}

void expect_bitwise(const sens::Result& a, const sens::Result& ref, const std::string& what) {
  EXPECT_EQ(a.status, ref.status) << what;
  EXPECT_EQ(after_backend(a.message), after_backend(ref.message)) << what;
  EXPECT_EQ(a.t_end, ref.t_end) << what;
  EXPECT_EQ(a.steps, ref.steps) << what;
  EXPECT_EQ(a.rejected_steps, ref.rejected_steps) << what;
  EXPECT_EQ(a.rhs_evaluations, ref.rhs_evaluations) << what;
  EXPECT_EQ(a.xf, ref.xf) << what;
  EXPECT_EQ(a.stm, ref.stm) << what;
  EXPECT_EQ(a.dxf_du, ref.dxf_du) << what;
  EXPECT_EQ(a.stt, ref.stt) << what;
  EXPECT_EQ(a.d2xf_dz2, ref.d2xf_dz2) << what;
}

// The worker of the GPU threads, run on the CPU, with the host's packing and assembly: `dual` and
// `hyperdual` bit for bit on every model (+ - * / and the libm functions are the same here), with
// three workers taking rows from one counter as the GPU threads do.
void expect_worker_is_dual_and_hyperdual(sens::Method method, int scale, Kernel kernel = Kernel::thread) {
  for (const auto& c : all_cases()) {
    for (int order : {1, 2}) {
      const int count = std::max(1, (order == 1 ? 12 : (c.name == "two_body" ? 6 : 3)) / scale);
      auto rows = perturbed_rows(c, order, count);
      for (auto& p : rows) p.integrator.method = method;
      const auto got = emulate_case(c, rows, 3, kernel);
      ASSERT_EQ(got.size(), rows.size());
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto ref = cpu_reference(c, rows[i]);
        ASSERT_TRUE(ref.ok()) << ref.message;
        expect_bitwise(got[i], ref, c.name + " order " + std::to_string(order) + " row " + std::to_string(i));
      }
    }
  }
}

TEST(CudaBatchHost, TheKernelsWorkerOnTheCpuIsDualAndHyperdualBitForBit) {
  expect_worker_is_dual_and_hyperdual(sens::Method::rk87, 1);
}

// The same worker compiled for Verner 9(8) (BatchWorker's tableau): `dual` and `hyperdual` run with
// IntegratorOptions::method = verner98, bit for bit.
TEST(CudaBatchHost, TheVerner98WorkerOnTheCpuIsDualAndHyperdualBitForBit) {
  expect_worker_is_dual_and_hyperdual(sens::Method::verner98, 3);
}

// The group kernel's worker, its lanes played in turn (the rhs once per direction in Dual<1>, once
// per Hessian entry in HyperPair; the combinations element by element): the same bits again, for
// every model, both orders and both methods.
TEST(CudaBatchHost, TheGroupWorkerOnTheCpuIsDualAndHyperdualBitForBit) {
  expect_worker_is_dual_and_hyperdual(sens::Method::rk87, 1, Kernel::group);
  expect_worker_is_dual_and_hyperdual(sens::Method::verner98, 3, Kernel::group);
}

// Failing rows carry their own status, message, t_end and partial result, as on the CPU, and do
// not disturb the rows around them: too many steps, a step-size floor above the span (underflow),
// a singular start (r = 0: non-finite), tf == t0 (no step, identities), a backward propagation.
std::vector<sens::Problem> rows_with_failures(const Case& c, int order) {
  auto rows = perturbed_rows(c, order, 7);
  rows[1].integrator.max_steps = 5;
  rows[2].integrator.min_step = 1e9;
  for (double& x : rows[3].x0) x = 0.0;
  rows[4].tf = rows[4].t0;
  rows[5].tf = -0.3 * rows[5].tf;
  return rows;
}

TEST(CudaBatchHost, FailingRowsAreTheCpusOnTheirOwnRows) {
  const Case c = all_cases()[0];
  for (const Kernel kernel : {Kernel::thread, Kernel::group})
    for (int order : {1, 2}) {
      const auto rows = rows_with_failures(c, order);
      const auto got = emulate_case(c, rows, 2, kernel);
      const sens::IntegrationStatus expected[] = {sens::IntegrationStatus::success,
                                                  sens::IntegrationStatus::too_many_steps,
                                                  sens::IntegrationStatus::step_size_underflow,
                                                  sens::IntegrationStatus::non_finite,
                                                  sens::IntegrationStatus::success,
                                                  sens::IntegrationStatus::success,
                                                  sens::IntegrationStatus::success};
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto ref = cpu_reference(c, rows[i]);
        EXPECT_EQ(ref.status, expected[i]) << "row " << i << ": " << ref.message;
        expect_bitwise(got[i], ref, "order " + std::to_string(order) + " row " + std::to_string(i));
        if (!got[i].ok()) {
          EXPECT_EQ(got[i].message.rfind("cuda: ", 0), 0u) << got[i].message;
          std::cout << "[ row " << i << " ] " << got[i].message << "\n";
        }
      }
      EXPECT_EQ(got[4].steps, 0);
      EXPECT_EQ(got[4].stm[0], 1.0);
    }
}

TEST(CudaBatchHost, PackedRowsAndTheirLayout) {
  const Case c = all_cases()[3];  // orbit_raising: 4 states, 1 control, parameters
  ASSERT_EQ(c.name, "orbit_raising");
  const auto& d = *c.dynamics;
  const int np = static_cast<int>(d.parameter_specs().size());
  EXPECT_EQ(batch::row_doubles(d), 4 + 1 + np + 2);
  EXPECT_EQ(batch::out_doubles(d, 1), 4 * (1 + 5));
  EXPECT_EQ(batch::out_doubles(d, 2), 4 * (1 + 5 + 15));
  EXPECT_EQ(sens::cuda_kernels::batch_parts(6, 2), 28);  // HyperDual<6>: value, 6, 21 (the symmetric half)
  EXPECT_EQ(batch::bytes_per_row(d, 1), (batch::row_doubles(d) + batch::out_doubles(d, 1)) * sizeof(double) +
                                            sizeof(sens::IntegratorOptions) + sizeof(sens::IntegrationStats));
  auto rows = perturbed_rows(c, 1, 3);
  rows[2].t0 = 0.25;
  rows[2].integrator.rtol = 1e-9;
  const int rd = batch::row_doubles(d);
  std::vector<double> in(2 * rd);
  std::vector<sens::IntegratorOptions> opts(2);
  batch::pack_rows(d, rows, 1, 2, in.data(), opts.data());  // rows 1 and 2
  for (int k = 0; k < 2; ++k) {
    const auto& p = rows[1 + k];
    const double* r = &in[k * rd];
    for (int i = 0; i < 4; ++i) EXPECT_EQ(r[i], p.x0[i]);
    EXPECT_EQ(r[4], p.u[0]);
    for (int i = 0; i < np; ++i) EXPECT_EQ(r[5 + i], p.params[i]);
    EXPECT_EQ(r[rd - 2], p.t0);
    EXPECT_EQ(r[rd - 1], p.tf);
    EXPECT_EQ(opts[k].rtol, p.integrator.rtol);
    EXPECT_EQ(opts[k].max_steps, p.integrator.max_steps);
  }
}

TEST(CudaBatchHost, ChunkSizes) {
  // 16 resident threads' worth, within the budget, within the batch, at least one row.
  EXPECT_EQ(batch::chunk_rows(1'000'000, 33792, 256, std::size_t{256} << 20, 0), 16 * 33792);
  EXPECT_EQ(batch::chunk_rows(1'000'000, 33792, 1760, std::size_t{256} << 20, 0), (256LL << 20) / 1760);
  EXPECT_EQ(batch::chunk_rows(1000, 33792, 1760, std::size_t{256} << 20, 0), 1000);
  EXPECT_EQ(batch::chunk_rows(1000, 33792, 1760, std::size_t{256} << 20, 7), 7);
  EXPECT_EQ(batch::chunk_rows(1000, 33792, 1760, 100, 0), 1);
  EXPECT_EQ(batch::chunk_rows(5, 0, 1760, 1 << 20, 0), 5);
}

TEST(CudaBatchHost, ChunksCoverTheBatchInOrder) {
  for (const long long total : {1LL, 7LL, 52LL, 1000LL}) {
    for (const long long per : {1LL, 7LL, 64LL, 5000LL}) {
      const auto plan = batch::chunks(total, per);
      ASSERT_EQ(static_cast<long long>(plan.size()), (total + per - 1) / per) << total << " / " << per;
      long long next = 0;
      for (const auto& c : plan) {
        EXPECT_EQ(c.first, next);
        EXPECT_GE(c.count, 1);
        EXPECT_LE(c.count, per);
        next += c.count;
      }
      EXPECT_EQ(next, total);
    }
  }
  EXPECT_TRUE(batch::chunks(0, 7).empty());
}

// What the GPU batch leaves to the CPU path (run_batch returns false): each rule names the row.
TEST(CudaBatchHost, WhatTheGpuBatchTakes) {
  const Case c = all_cases()[0];
  const auto base = perturbed_rows(c, 2, 3);
  EXPECT_EQ(batch::ineligible(*c.dynamics, base), "");
  auto expect_refused = [&](std::vector<sens::Problem> rows, const std::string& says) {
    const std::string why = batch::ineligible(*c.dynamics, rows);
    EXPECT_NE(why.find(says), std::string::npos) << "'" << why << "' should say '" << says << "'";
  };
  auto rows = base;
  rows[1].order = 1;
  expect_refused(rows, "row 1 asks for order 1, row 0 for 2");
  rows = base;
  rows[2].times = {100.0};
  expect_refused(rows, "row 2 asks for outputs along the way");
  rows = base;
  rows[1].wrt = {"mu"};
  expect_refused(rows, "row 1 asks for parameter derivatives");
  rows = base;
  rows[2].record_mesh = true;
  expect_refused(rows, "row 2 asks for the mesh");
  rows = base;
  rows[1].options = {{"batch_block", "64"}};
  expect_refused(rows, "row 1 has other backend options");
  rows = base;
  rows[2].integrator.safety = 2.0;
  expect_refused(rows, "row 2: safety must be in the (0, 1] range, but a value of 2 was given");
  rows = base;
  rows[1].integrator.method = sens::Method::verner98;
  expect_refused(rows, "row 1 asks for method verner98, row 0 for rk87");
  for (auto& p : rows) p.integrator.method = sens::Method::verner98;
  EXPECT_EQ(batch::ineligible(*c.dynamics, rows), "");
  expect_refused({}, "no rows");
  const sens::ModelDynamics<NineStates> nine("struct NineStates {};", "NineStates");
  sens::Problem p;
  p.x0.assign(9, 1.0);
  p.tf = 1.0;
  const std::vector<sens::Problem> wide = {p};
  EXPECT_NE(batch::ineligible(nine, wide).find("dimension 9 is outside [1, 8]"), std::string::npos);
  const sens_test::ResourcedDynamics no_source(sens_in_tree::model_ptr("two_body"), "", "");
  EXPECT_NE(batch::ineligible(no_source, base).find("no device source"), std::string::npos);
}

// Without a device the batch goes to the CPU path, whose propagation says what is missing, naming
// the row.
TEST(CudaBatchNoDevice, TheBatchSaysThatNoDeviceIsPresent) {
  std::string why;
  if (sens::backends::cuda::device_available(&why)) GTEST_SKIP() << "a device is present";
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  const Case c = all_cases()[0];
  const auto rows = perturbed_rows(c, 1, 3);
  try {
    sens::BatchOptions one_thread;
    one_thread.threads = 1;
    (void)sens::propagate_batch(*c.dynamics, cuda, rows, one_thread);
    FAIL() << "expected Error(device)";
  } catch (const sens::Error& e) {
    EXPECT_EQ(e.kind(), sens::ErrorKind::device);
    EXPECT_NE(std::string(e.what()).find("batch row 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no CUDA device"), std::string::npos) << e.what();
  }
}

// ---- on a device ----

// Max relative difference (sens_test::max_rel_diff: max |a - b| / max |b|) of every array of a
// row against its reference, the worst over the arrays.
double row_diff(const sens::Result& a, const sens::Result& ref) {
  double d = max_rel_diff(a.xf, ref.xf);
  d = nan_max(d, max_rel_diff(a.stm, ref.stm));
  if (!ref.dxf_du.empty()) d = nan_max(d, max_rel_diff(a.dxf_du, ref.dxf_du));
  if (!ref.stt.empty()) d = nan_max(d, max_rel_diff(a.stt, ref.stt));
  if (!ref.d2xf_dz2.empty()) d = nan_max(d, max_rel_diff(a.d2xf_dz2, ref.d2xf_dz2));
  return d;
}

// The models that use only + - * / sqrt: the GPU's arithmetic is the CPU's, bit for bit (the
// controller's roots are erk::kth_root's, + - * / only). The others call sin, cos and exp, whose
// CUDA and glibc results may differ by an ulp: their values agree to rounding, and since an ulp in
// a stage can flip an accept / reject decision at tight tolerances, so may their meshes.
bool exact_arithmetic(const Case& c) { return c.name == "two_body" || c.name == "two_body_j2" || c.name == "cr3bp"; }

// Every row of a GPU batch against its CPU reference: bit for bit (expect_bitwise) for the models of
// exact arithmetic; for the others the same status, the arrays within `bound` and, unless their
// meshes may differ, the same step counts. Returns the worst difference. (A failed row: the same
// status, the same words up to " at t = " and t_end to rounding.) `evaluations`: compare the rhs
// evaluation counts too (not for the per-step algorithm, which counts its re-takes).
double compare_rows(const Case& c, const std::vector<sens::Problem>& rows, const std::vector<sens::Result>& got,
                    double bound, const std::string& what, std::size_t stride = 1, bool evaluations = true) {
  EXPECT_EQ(got.size(), rows.size()) << what;
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(rows.size(), got.size()); i += stride) {
    const auto ref = cpu_reference(c, rows[i]);
    const std::string row = what + " row " + std::to_string(i);
    if (exact_arithmetic(c) && evaluations) {
      expect_bitwise(got[i], ref, row);
      continue;
    }
    EXPECT_EQ(got[i].status, ref.status) << row << ": " << got[i].message << " / " << ref.message;
    EXPECT_EQ(got[i].xf.size(), ref.xf.size()) << row;
    EXPECT_EQ(got[i].stm.size(), ref.stm.size()) << row;
    EXPECT_EQ(got[i].stt.size(), ref.stt.size()) << row;
    EXPECT_EQ(got[i].dxf_du.size(), ref.dxf_du.size()) << row;
    EXPECT_EQ(got[i].d2xf_dz2.size(), ref.d2xf_dz2.size()) << row;
    if (exact_arithmetic(c)) {
      EXPECT_EQ(got[i].steps, ref.steps) << row;
      EXPECT_EQ(got[i].rejected_steps, ref.rejected_steps) << row;
    }
    if (!ref.ok()) {
      const std::string a = after_backend(got[i].message), b = after_backend(ref.message);
      EXPECT_EQ(a.substr(0, a.find(" at t = ")), b.substr(0, b.find(" at t = "))) << row;
      EXPECT_LE(std::abs(got[i].t_end - ref.t_end), 1e-12 * std::max(1.0, std::abs(ref.t_end))) << row;
      continue;
    }
    worst = nan_max(worst, row_diff(got[i], ref));
  }
  EXPECT_LE(worst, bound) << what;  // a NaN (nan_max) fails
  return worst;
}

void expect_gpu_batch_agrees_row_by_row(sens::Method method, int scale, const char* kernel = "group",
                                        const char* only = nullptr) {
  SENS_REQUIRE_DEVICE();
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  for (const auto& c : all_cases()) {
    if (only != nullptr && c.name != only) continue;
    for (int order : {1, 2}) {
      auto rows = perturbed_rows(c, order, (order == 1 ? 200 : 60) / scale);
      for (auto& p : rows) {
        p.integrator.method = method;
        p.options = {{"batch_kernel", kernel}};
      }
      const auto got = sens::propagate_batch(*c.dynamics, cuda, rows);
      const std::string what =
          c.name + " order " + std::to_string(order) + " " + sens::to_string(method) + " " + kernel + " kernel";
      const double worst = compare_rows(c, rows, got, exact_arithmetic(c) ? 1e-12 : 1e-9, what);
      std::cout << "[ gpu batch ] " << what << ": " << rows.size() << " rows, max rel diff vs "
                << (order == 1 ? "dual" : "hyperdual") << " " << worst << "\n";
      ASSERT_FALSE(got.empty());
      for (const auto& d : got.front().diagnostics) std::cout << "[ diag ] " << d << "\n";
      EXPECT_NE(got.front().diagnostics.empty() ? std::string() : got.front().diagnostics.back(), std::string())
          << "the GPU batch describes its run in the first row's diagnostics";
    }
  }
}

TEST(CudaBatch, AgreesWithDualAndHyperdualRowByRowOnEveryModel) {
  expect_gpu_batch_agrees_row_by_row(sens::Method::rk87, 1);
}

// The thread kernel (one trajectory per thread) likewise, on two_body.
TEST(CudaBatch, TheThreadKernelAgreesWithDualAndHyperdualRowByRow) {
  expect_gpu_batch_agrees_row_by_row(sens::Method::rk87, 4, "thread", "two_body");
}

// The batch kernel compiled for Verner 9(8), against `dual` / `hyperdual` with that method.
TEST(CudaBatch, Verner98AgreesWithDualAndHyperdualRowByRowOnEveryModel) {
  expect_gpu_batch_agrees_row_by_row(sens::Method::verner98, 4);
}

// With the first step size given (no starting-step heuristic at all), two_body's trajectories are
// the CPU's bit for bit: the same operations in the same order, IEEE double, no FMA.
TEST(CudaBatch, TwoBodyWithAGivenFirstStepIsTheCpuBitForBit) {
  SENS_REQUIRE_DEVICE();
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  const Case c = all_cases()[0];
  for (int order : {1, 2}) {
    auto rows = perturbed_rows(c, order, 40);
    for (auto& p : rows) p.integrator.initial_step = 60.0;
    const auto got = sens::propagate_batch(*c.dynamics, cuda, rows);
    ASSERT_EQ(got.size(), rows.size());
    int same = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto ref = cpu_reference(c, rows[i]);
      same += got[i].xf == ref.xf && got[i].stm == ref.stm && got[i].stt == ref.stt;
      expect_bitwise(got[i], ref, "order " + std::to_string(order) + " row " + std::to_string(i));
    }
    std::cout << "[ gpu batch ] two_body order " << order << ": " << same << " of " << rows.size()
              << " rows bit for bit\n";
  }
}

TEST(CudaBatch, FailingRowsKeepTheirStatusAndDoNotStopTheOthers) {
  SENS_REQUIRE_DEVICE();
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  const Case c = all_cases()[0];
  for (int order : {1, 2}) {
    const auto rows = rows_with_failures(c, order);
    const auto got = sens::propagate_batch(*c.dynamics, cuda, rows);
    compare_rows(c, rows, got, 1e-12, "failures, order " + std::to_string(order));
    EXPECT_EQ(got[1].status, sens::IntegrationStatus::too_many_steps);
    EXPECT_EQ(got[2].status, sens::IntegrationStatus::step_size_underflow);
    EXPECT_EQ(got[3].status, sens::IntegrationStatus::non_finite);
    EXPECT_TRUE(got[4].ok() && got[4].steps == 0);
    for (std::size_t i = 0; i < got.size(); ++i)
      if (!got[i].ok()) std::cout << "[ row " << i << " ] " << got[i].message << "\n";
  }
}

// Many chunks (7 rows each, the last one short, two slots in turn) and a single chunk give the
// same bits; two models, orders 1 and 2.
TEST(CudaBatch, ABatchOfManyChunksIsTheBatchOfOne) {
  SENS_REQUIRE_DEVICE();
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  for (const auto& c : all_cases()) {
    if (c.name != "two_body" && c.name != "orbit_raising") continue;
    for (int order : {1, 2}) {
      auto rows = perturbed_rows(c, order, 52);
      const auto one = sens::propagate_batch(*c.dynamics, cuda, rows);
      for (auto& p : rows) p.options = {{"batch_chunk", "7"}};
      const auto many = sens::propagate_batch(*c.dynamics, cuda, rows);
      ASSERT_EQ(many.size(), one.size());
      for (std::size_t i = 0; i < one.size(); ++i) {
        const std::string what = c.name + " order " + std::to_string(order) + " row " + std::to_string(i);
        EXPECT_EQ(many[i].xf, one[i].xf) << what;
        EXPECT_EQ(many[i].stm, one[i].stm) << what;
        EXPECT_EQ(many[i].stt, one[i].stt) << what;
        EXPECT_EQ(many[i].dxf_du, one[i].dxf_du) << what;
        EXPECT_EQ(many[i].steps, one[i].steps) << what;
      }
      ASSERT_FALSE(many.front().diagnostics.empty());
      EXPECT_NE(many.front().diagnostics.back().find("in 8 chunk(s) of at most 7"), std::string::npos)
          << many.front().diagnostics.back();
      compare_rows(c, rows, many, exact_arithmetic(c) ? 1e-12 : 1e-9, c.name + " chunks of 7", 5);
    }
  }
}

// Far more trajectories than threads (one block of 32 threads per SM): each thread takes many
// rows from the counter; every 50th row against the CPU.
TEST(CudaBatch, ManyTrajectoriesPerThread) {
  SENS_REQUIRE_DEVICE();
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  const Case c = all_cases()[0];
  auto rows = perturbed_rows(c, 1, 20000, 1e-12);
  for (auto& p : rows) p.options = {{"batch_block", "32"}, {"batch_blocks_per_sm", "1"}, {"batch_chunk", "6000"}};
  const auto got = sens::propagate_batch(*c.dynamics, cuda, rows);
  const double worst = compare_rows(c, rows, got, 1e-12, "20000 rows", 50);
  std::cout << "[ gpu batch ] 20000 rows, 32 threads per SM: max rel diff (every 50th row) " << worst << "\n";
  for (const auto& d : got.front().diagnostics) std::cout << "[ diag ] " << d << "\n";
}

// batch=cpu sends the rows through the per-step propagation (the heterogeneous algorithm) on CPU
// threads instead: no batch diagnostics, the same results to rounding.
TEST(CudaBatch, TheCpuPathWhenAskedOrNeeded) {
  SENS_REQUIRE_DEVICE();
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  const Case c = all_cases()[0];
  auto rows = perturbed_rows(c, 1, 4);
  for (auto& p : rows) p.options = {{"batch", "cpu"}};
  sens::BatchOptions two_threads;
  two_threads.threads = 2;
  const auto got = sens::propagate_batch(*c.dynamics, cuda, rows, two_threads);
  compare_rows(c, rows, got, 1e-11, "batch=cpu", 1, false);
  for (const auto& r : got)
    for (const auto& d : r.diagnostics) EXPECT_EQ(d.find("cuda batch"), std::string::npos) << d;
}

}  // namespace

// The batch throughput table (bench/device/run.sh runs it where bench/batch_bench.cpp is not in the
// tree): one revolution of the seed orbit at rtol = atol = 1e-14, orders 1 and 2, the GPU batch
// against the CPU batch (`dual` / `hyperdual` over SENS_BATCH_THROUGHPUT_THREADS threads, default
// all) for the sizes of SENS_BATCH_THROUGHPUT_SIZES (default 10^3..10^6; the CPU up to
// SENS_BATCH_THROUGHPUT_CPU_MAX rows, default 10^5), as CSV to SENS_BATCH_THROUGHPUT_CSV.
TEST(CudaBatch, ThroughputWhenAsked) {
  const char* csv = std::getenv("SENS_BATCH_THROUGHPUT_CSV");
  if (csv == nullptr) GTEST_SKIP() << "set SENS_BATCH_THROUGHPUT_CSV=<file> to measure the batch throughput";
  SENS_REQUIRE_DEVICE();
  auto env_long = [](const char* name, long fallback) {
    const char* v = std::getenv(name);
    return v != nullptr ? std::atol(v) : fallback;
  };
  const int threads = static_cast<int>(env_long("SENS_BATCH_THROUGHPUT_THREADS", 0));
  const long cpu_max = env_long("SENS_BATCH_THROUGHPUT_CPU_MAX", 100000);
  std::vector<long> sizes;
  {
    const char* s = std::getenv("SENS_BATCH_THROUGHPUT_SIZES");
    std::istringstream in(s != nullptr ? s : "1000,10000,100000,1000000");
    std::string item;
    while (std::getline(in, item, ',')) sizes.push_back(std::atol(item.c_str()));
  }
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  Case c = all_cases()[0];
  c.tof = seed_period();
  std::ofstream out(csv);
  out << "order,rows,backend,threads,seconds,trajectories_per_second,steps_per_row,ns_per_step_per_trajectory,"
         "max_rel_diff_vs_cpu\n";
  for (int order : {1, 2}) {
    (void)sens::propagate_batch(*c.dynamics, cuda, perturbed_rows(c, order, 256, 1e-14));  // module, buffers
    for (long size : sizes) {
      auto rows = perturbed_rows(c, order, static_cast<int>(size), 1e-14);
      for (auto& p : rows) p.tf = c.tof;  // one revolution for every row
      auto timed = [&](const sens::SensitivityBackend& b, int nthreads) {
        sens::BatchOptions o;
        o.threads = nthreads;
        const auto t0 = std::chrono::steady_clock::now();
        auto r = sens::propagate_batch(*c.dynamics, b, rows, o);
        return std::make_pair(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                              std::move(r));
      };
      (void)timed(cuda, 0);  // grows the pinned and device buffers to this size first
      auto [gpu_s, gpu] = timed(cuda, 0);
      double steps = 0.0;
      for (const auto& r : gpu) steps += static_cast<double>(r.steps);
      steps /= static_cast<double>(gpu.size());
      double diff = std::numeric_limits<double>::quiet_NaN();
      std::string cpu_line;
      if (size <= cpu_max) {
        auto [cpu_s, cpu] = timed(forward_mode_backend(order), threads);
        diff = 0.0;
        for (std::size_t i = 0; i < cpu.size(); i += std::max<std::size_t>(1, cpu.size() / 1000))
          diff = nan_max(diff, row_diff(gpu[i], cpu[i]));
        const int used = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        cpu_line =
            fmt::format("{},{},{},{},{:.6f},{:.1f},{:.2f},{:.3f},\n", order, size, order == 1 ? "dual" : "hyperdual",
                        used, cpu_s, size / cpu_s, steps, 1e9 * cpu_s / (size * steps));
      }
      out << fmt::format("{},{},cuda,gpu,{:.6f},{:.1f},{:.2f},{:.3f},{:.3g}\n", order, size, gpu_s, size / gpu_s, steps,
                         1e9 * gpu_s / (size * steps), diff)
          << cpu_line;
      out.flush();
      std::cout << "[ throughput ] order " << order << " rows " << size << ": GPU " << size / gpu_s << " /s"
                << (cpu_line.empty() ? std::string() : ", CPU line " + cpu_line) << " max rel diff " << diff << "\n";
      for (const auto& d : gpu.front().diagnostics) std::cout << "[ diag ] " << d << "\n";
      if (size != 100000) continue;
      // The launch shape at 10^5 rows: fewer resident threads keep more of the stages in L2.
      for (const char* block : {"32", "64", "128", "256"})
        for (const char* per_sm : {"1", "2", "4", "0"}) {
          for (auto& p : rows) p.options = {{"batch_block", block}, {"batch_blocks_per_sm", per_sm}};
          const auto [s, r] = timed(cuda, 0);
          out << fmt::format("{},{},cuda[batch_block={} batch_blocks_per_sm={}],gpu,{:.6f},{:.1f},{:.2f},{:.3f},\n",
                             order, size, block, per_sm, s, size / s, steps, 1e9 * s / (size * steps));
          out.flush();
          std::cout << "[ shape ] order " << order << " block " << block << " per SM " << per_sm << ": " << size / s
                    << " /s; " << r.front().diagnostics.back() << "\n";
        }
      for (auto& p : rows) p.options = {};
    }
  }
}
