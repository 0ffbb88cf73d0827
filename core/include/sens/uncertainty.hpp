// sens: mapping a Gaussian initial state through a propagation with the
// state-transition expansion of first order (the STM) and second order (the STM and the STT), and
// checking it against a Monte Carlo batch.
//
// With dx0 ~ N(0, P0) about the mean m0 and the map expanded to second order about m0,
//   dxf_i = Phi_ia dx0_a + 1/2 Psi_iab dx0_a dx0_b,
// the moments of a zero-mean Gaussian (odd ones vanish; Isserlis' theorem for the fourth:
// E[dx_a dx_b dx_c dx_d] = P_ab P_cd + P_ac P_bd + P_ad P_bc) give (Park and Scheeres 2006,
// "Nonlinear mapping of Gaussian statistics: theory and applications to spacecraft trajectory
// design", J. Guid. Control Dyn. 29(6), 2006, the second-order case with a Gaussian initial state):
//   mean:       m_i = phi_i(m0) + 1/2 Psi_iab P_ab
//   covariance: P_ij = Phi_ia Phi_jb P_ab + 1/4 Psi_iab Psi_jcd (P_ab P_cd + P_ac P_bd + P_ad P_bc)
//                      - (1/2 Psi_iab P_ab)(1/2 Psi_jcd P_cd)
//                    = (Phi P Phi^T)_ij + 1/2 tr(Psi_i P Psi_j P)
// (Psi_i is the symmetric n x n slab d2 xf_i / dx0 dx0; the P_ab P_cd term cancels the product of
// the mean shifts, and the two remaining Isserlis terms are equal by that symmetry). To first order
// m = phi(m0) and P = Phi P0 Phi^T.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <sens/backend.hpp>
#include <sens/batch.hpp>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE

struct Gaussian {
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
};

// The first-order map of N(m0, P0): (xf, Phi P0 Phi^T). `stm` row-major n x n as in Result.
[[nodiscard]] Gaussian map_first_order(const std::vector<double>& xf, const std::vector<double>& stm,
                                       const Eigen::MatrixXd& p0);
// The second-order map (see above). `stt` as Result::stt, n x n x n.
[[nodiscard]] Gaussian map_second_order(const std::vector<double>& xf, const std::vector<double>& stm,
                                        const std::vector<double>& stt, const Eigen::MatrixXd& p0);

// `count` draws of N(mean, covariance): mean + L z with L the Cholesky factor of the covariance and
// z standard normal from Box-Muller on a std::mt19937_64 seeded with `seed` (the same numbers on
// every platform, unlike std::normal_distribution). Error(invalid_input) for a covariance that is
// not square of the mean's size, not finite, not symmetric (to 1e-12 relative) or not positive
// definite.
[[nodiscard]] std::vector<Eigen::VectorXd> gaussian_samples(const Eigen::VectorXd& mean,
                                                            const Eigen::MatrixXd& covariance, std::size_t count,
                                                            std::uint64_t seed);

// The sample mean and the unbiased (N - 1) sample covariance; at least two samples.
[[nodiscard]] Gaussian sample_statistics(const std::vector<Eigen::VectorXd>& samples);

// Distances from a reference Gaussian (a Monte Carlo sample) in its own metric, L L^T its
// covariance: |L^-1 (mean - reference.mean)| and |L^-1 covariance L^-T - I|_F. Each direction is
// weighed by the reference's spread, so a long, noisy along-track axis does not hide the others.
[[nodiscard]] double whitened_mean_distance(const Gaussian& reference, const Eigen::VectorXd& mean);
[[nodiscard]] double whitened_covariance_distance(const Gaussian& reference, const Eigen::MatrixXd& covariance);

struct UncertaintyOptions {
  std::size_t monte_carlo = 0;  // samples; 0: none
  std::uint64_t seed = 1;
  // The backend that propagates the samples (only their final states are used), at the lowest
  // order it computes; null: the backend of the expansion.
  const SensitivityBackend* sampler = nullptr;
  BatchOptions batch;        // threads and progress of the Monte Carlo batch
  bool keep_samples = true;  // UncertaintyResult::samples_xf
};

struct UncertaintyResult {
  Result nominal;                       // the mean propagated with its STM (and STT at order 2)
  Gaussian first;                       // first-order map
  Gaussian second;                      // second-order map (empty unless problem.order == 2)
  Gaussian monte_carlo;                 // sample statistics of the final states (empty without samples)
  std::size_t samples = 0, failed = 0;  // failed samples are left out of the statistics
  std::vector<Eigen::VectorXd> samples_xf;
};

// Propagates the mean `problem.x0` (problem.order 1 or 2) with `backend` and maps N(x0, p0) to
// first and, at order 2, second order; with options.monte_carlo samples, also propagates that many
// draws as one batch (propagate_batch). Error(invalid_input) for a bad covariance (see
// gaussian_samples), Error(integration) when the mean's propagation fails, and when fewer than two
// samples succeed.
[[nodiscard]] UncertaintyResult propagate_uncertainty(const Dynamics& dynamics, const SensitivityBackend& backend,
                                                      const Problem& problem, const Eigen::MatrixXd& p0,
                                                      const UncertaintyOptions& options = {});

SENS_END_NAMESPACE
