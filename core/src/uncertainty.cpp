#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/uncertainty.hpp>

SENS_BEGIN_NAMESPACE

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

[[noreturn]] void refuse(const std::string& message) { throw Error(ErrorKind::invalid_input, message); }

void check_covariance(const Eigen::MatrixXd& p, Eigen::Index n) {
  if (p.rows() != n || p.cols() != n)
    refuse(fmt::format("covariance: expected {} x {} (the state dimension), but {} x {} was given", n, n, p.rows(),
                       p.cols()));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!std::isfinite(p(i, j)))
        refuse(fmt::format("covariance: entry ({}, {}) is {}; expected a finite number", i + 1, j + 1, p(i, j)));
    }
  }
  const double scale = p.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      if (std::abs(p(i, j) - p(j, i)) > 1e-12 * scale)
        refuse(fmt::format("covariance: not symmetric: entry ({}, {}) is {:.17g} but ({}, {}) is {:.17g}", i + 1, j + 1,
                           p(i, j), j + 1, i + 1, p(j, i)));
    }
  }
}

// L with L L^T = p, or an Error.
Eigen::MatrixXd cholesky_factor(const Eigen::MatrixXd& p) {
  const Eigen::LLT<Eigen::MatrixXd> llt(p);
  if (llt.info() != Eigen::Success)
    refuse(
        "covariance: not positive definite (its Cholesky factorisation failed); a zero variance needs a tiny "
        "positive one instead");
  return llt.matrixL();
}

void check_sizes(const std::vector<double>& xf, const std::vector<double>& stm, const Eigen::MatrixXd& p0) {
  const auto n = static_cast<Eigen::Index>(xf.size());
  if (stm.size() != xf.size() * xf.size())
    refuse(fmt::format("uncertainty: the STM has {} entries; expected {} for a state of {}", stm.size(),
                       xf.size() * xf.size(), xf.size()));
  check_covariance(p0, n);
}

// A standard normal pair from two uniform doubles in (0, 1] and [0, 1) (Box and Muller 1958).
std::pair<double, double> box_muller(std::mt19937_64& g) {
  // 53 random bits -> [0, 1); 1 - u is in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - static_cast<double>(g() >> 11) * 0x1.0p-53;
  const double u2 = static_cast<double>(g() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  return {r * std::cos(a), r * std::sin(a)};
}

}  // namespace

Gaussian map_first_order(const std::vector<double>& xf, const std::vector<double>& stm, const Eigen::MatrixXd& p0) {
  check_sizes(xf, stm, p0);
  const auto n = static_cast<Eigen::Index>(xf.size());
  const Eigen::Map<const RowMajor> phi(stm.data(), n, n);
  Gaussian g;
  g.mean = Eigen::Map<const Eigen::VectorXd>(xf.data(), n);
  g.covariance = phi * p0 * phi.transpose();
  return g;
}

Gaussian map_second_order(const std::vector<double>& xf, const std::vector<double>& stm, const std::vector<double>& stt,
                          const Eigen::MatrixXd& p0) {
  check_sizes(xf, stm, p0);
  const auto n = static_cast<Eigen::Index>(xf.size());
  if (stt.size() != xf.size() * xf.size() * xf.size())
    refuse(fmt::format("uncertainty: the STT has {} entries; expected {} for a state of {}", stt.size(),
                       xf.size() * xf.size() * xf.size(), xf.size()));
  Gaussian g = map_first_order(xf, stm, p0);
  // B_i = Psi_i P0 (n x n each): the mean shift is 1/2 tr(B_i), the covariance term 1/2 tr(B_i B_j).
  std::vector<Eigen::MatrixXd> b(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Map<const RowMajor> psi(stt.data() + static_cast<std::size_t>(i * n * n), n, n);
    b[static_cast<std::size_t>(i)] = psi * p0;
    g.mean(i) += 0.5 * b[static_cast<std::size_t>(i)].trace();
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) {
      // tr(B_i B_j) = sum_ab (B_i)_ab (B_j)_ba
      const double t =
          (b[static_cast<std::size_t>(i)].array() * b[static_cast<std::size_t>(j)].transpose().array()).sum();
      g.covariance(i, j) += 0.5 * t;
      if (j != i) g.covariance(j, i) += 0.5 * t;
    }
  }
  return g;
}

std::vector<Eigen::VectorXd> gaussian_samples(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance,
                                              std::size_t count, std::uint64_t seed) {
  const Eigen::Index n = mean.size();
  check_covariance(covariance, n);
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success)
    refuse(
        "covariance: not positive definite (its Cholesky factorisation failed); a zero variance needs a tiny "
        "positive one instead");
  const Eigen::MatrixXd l = llt.matrixL();
  std::mt19937_64 g(seed);
  std::vector<Eigen::VectorXd> out;
  out.reserve(count);
  Eigen::VectorXd z(n);
  for (std::size_t k = 0; k < count; ++k) {
    for (Eigen::Index i = 0; i < n; i += 2) {
      const auto [a, c] = box_muller(g);
      z(i) = a;
      if (i + 1 < n) z(i + 1) = c;
    }
    out.emplace_back(mean + l * z);
  }
  return out;
}

Gaussian sample_statistics(const std::vector<Eigen::VectorXd>& samples) {
  if (samples.size() < 2)
    refuse(fmt::format("sample statistics need at least 2 samples, but {} were given", samples.size()));
  const Eigen::Index n = samples.front().size();
  Gaussian g;
  g.mean = Eigen::VectorXd::Zero(n);
  for (const auto& s : samples) g.mean += s;
  g.mean /= static_cast<double>(samples.size());
  g.covariance = Eigen::MatrixXd::Zero(n, n);
  for (const auto& s : samples) {
    const Eigen::VectorXd d = s - g.mean;
    g.covariance += d * d.transpose();
  }
  g.covariance /= static_cast<double>(samples.size() - 1);
  return g;
}

namespace {

Eigen::MatrixXd reference_factor(const Gaussian& reference) {
  const Eigen::LLT<Eigen::MatrixXd> llt(reference.covariance);
  if (llt.info() != Eigen::Success) refuse("uncertainty: the reference covariance is not positive definite");
  return llt.matrixL();
}

}  // namespace

double whitened_mean_distance(const Gaussian& reference, const Eigen::VectorXd& mean) {
  const Eigen::MatrixXd l = reference_factor(reference);
  return l.triangularView<Eigen::Lower>().solve(mean - reference.mean).norm();
}

double whitened_covariance_distance(const Gaussian& reference, const Eigen::MatrixXd& covariance) {
  const Eigen::MatrixXd l = reference_factor(reference);
  const Eigen::MatrixXd a = l.triangularView<Eigen::Lower>().solve(covariance);
  const Eigen::MatrixXd w = l.triangularView<Eigen::Lower>().solve(a.transpose());
  return (w - Eigen::MatrixXd::Identity(w.rows(), w.cols())).norm();
}

UncertaintyResult propagate_uncertainty(const Dynamics& d, const SensitivityBackend& b, const Problem& problem,
                                        const Eigen::MatrixXd& p0, const UncertaintyOptions& options) {
  if (problem.order != 1 && problem.order != 2)
    refuse(fmt::format("uncertainty: order must be 1 (STM) or 2 (STM and STT), but {} was given", problem.order));
  const auto n = static_cast<Eigen::Index>(d.state_dim());
  check_covariance(p0, n);
  (void)cholesky_factor(p0);
  const Eigen::Map<const Eigen::VectorXd> m0(problem.x0.data(), static_cast<Eigen::Index>(problem.x0.size()));
  // Drawn (and the covariance factorised) before any propagation, so a bad covariance costs nothing.
  std::vector<Eigen::VectorXd> draws;
  if (options.monte_carlo > 0) {
    if (options.monte_carlo < 2)
      refuse(fmt::format("uncertainty: a Monte Carlo run needs at least 2 samples, but {} was given",
                         options.monte_carlo));
    if (problem.x0.size() != static_cast<std::size_t>(n))
      refuse(fmt::format("uncertainty: the mean has {} components; expected {}", problem.x0.size(), n));
    draws = gaussian_samples(m0, p0, options.monte_carlo, options.seed);
  }

  UncertaintyResult out;
  out.nominal = propagate(d, b, problem);
  out.nominal.throw_if_failed();
  out.first = map_first_order(out.nominal.xf, out.nominal.stm, p0);
  if (problem.order == 2) out.second = map_second_order(out.nominal.xf, out.nominal.stm, out.nominal.stt, p0);
  if (draws.empty()) return out;

  const SensitivityBackend& sampler = options.sampler ? *options.sampler : b;
  std::vector<Problem> rows(draws.size(), problem);
  const int order = *std::min_element(sampler.orders().begin(), sampler.orders().end());
  for (std::size_t k = 0; k < draws.size(); ++k) {
    rows[k].x0.assign(draws[k].data(), draws[k].data() + n);
    rows[k].order = order;
    rows[k].times.clear();
    rows[k].wrt.clear();
    rows[k].record_mesh = false;
    rows[k].monitor = nullptr;
    if (options.sampler) rows[k].options.clear();  // the expansion's backend options are not the sampler's
  }
  const std::vector<Result> results = propagate_batch(d, sampler, rows, options.batch);
  std::vector<Eigen::VectorXd> finals;
  finals.reserve(results.size());
  for (const Result& r : results) {
    if (r.status == IntegrationStatus::cancelled)
      throw Error(ErrorKind::cancelled, "uncertainty: the Monte Carlo batch was cancelled");
    if (!r.ok()) {
      ++out.failed;
      continue;
    }
    finals.emplace_back(Eigen::Map<const Eigen::VectorXd>(r.xf.data(), n));
  }
  out.samples = finals.size();
  if (finals.size() < 2)
    throw Error(ErrorKind::integration,
                fmt::format("uncertainty: only {} of {} Monte Carlo samples propagated successfully", finals.size(),
                            results.size()));
  out.monte_carlo = sample_statistics(finals);
  if (options.keep_samples) out.samples_xf = std::move(finals);
  return out;
}

SENS_END_NAMESPACE
