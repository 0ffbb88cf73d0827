"""sens.uncertainty (sens::propagate_uncertainty): the first- and second-order maps of a Gaussian
checked against numpy formulas over sens.propagate's own STM and STT (independent of the engine's
formula code), the Monte Carlo batch against both, and the refusals of a bad covariance."""

import pickle
import re

import numpy as np
import pytest
from conftest import SEED_PERIOD, SEED_X0, assert_bits_equal

import sens

# An (n, n) covariance with correlations: 1 km / 1 m/s spreads, every pair correlated, so that a
# mix-up of rows and columns or of components shows (position in km, velocity in km/s).
_SCALE = np.array([1.0, 1.0, 1.0, 1e-3, 1e-3, 1e-3])
_A = np.random.default_rng(13).normal(size=(6, 6))
_CORR = _A @ _A.T + 6.0 * np.eye(6)
_D = 1.0 / np.sqrt(np.diag(_CORR))
P0 = (_D[:, None] * _CORR * _D[None, :]) * np.outer(_SCALE, _SCALE)
P0 = 0.5 * (P0 + P0.T)  # symmetric to the last bit
P0_DIAG = np.diag([1.0, 1.0, 1.0, 1e-6, 1e-6, 1e-6])  # 1 km, 1 m/s per axis


def assert_close_scaled(got, want, rtol, what):
    """Covariance entries within rtol of sqrt(want_ii want_jj) (each entry relative to the spreads of
    its row and column, so that km^2 and (km/s)^2 entries are both held to rtol)."""
    scale = np.sqrt(np.outer(np.diag(want), np.diag(want)))
    err = np.abs(got - want) / scale
    assert err.max() <= rtol, f"{what}: worst relative error {err.max():.3g} at {np.unravel_index(err.argmax(), err.shape)}"


def test_first_order_is_phi_p0_phi_transposed():
    tof = 0.7 * SEED_PERIOD
    r = sens.propagate("two_body", "hyperdual", SEED_X0, tof, order=1)
    u = sens.uncertainty("two_body", "hyperdual", SEED_X0, tof, P0, order=1)
    # the nominal is sens.propagate's result for the same problem, and the first-order mean is its xf
    assert_bits_equal(u.nominal.xf, r.xf, "nominal xf")
    assert_bits_equal(u.nominal.stm, r.stm, "nominal stm")
    assert_bits_equal(u.first_mean, r.xf, "first-order mean")
    phi = r.stm
    want = phi @ P0 @ phi.T
    assert u.first_covariance.shape == (6, 6)
    assert_close_scaled(u.first_covariance, want, 1e-12, "first-order covariance")
    assert np.abs(u.first_covariance - want).max() <= 1e-12 * np.abs(want).max()
    assert u.order == 1 and u.nominal.stt is None
    assert u.second_mean is None and u.second_covariance is None
    assert u.monte_carlo_mean is None and u.monte_carlo_covariance is None and u.samples_xf is None
    assert (u.samples, u.failed) == (0, 0)
    assert_bits_equal(u.covariance, P0, "covariance kept")
    assert not u.first_covariance.flags.writeable


def test_second_order_mean_and_covariance_match_numpy():
    tof = 0.7 * SEED_PERIOD
    r = sens.propagate("two_body", "hyperdual", SEED_X0, tof, order=2)
    u = sens.uncertainty("two_body", "hyperdual", SEED_X0, tof, P0)  # order 2 by default
    assert u.order == 2
    assert_bits_equal(u.nominal.stt, r.stt, "nominal stt")
    assert_bits_equal(u.first_mean, r.xf, "first-order mean")
    phi, psi = r.stm, r.stt
    shift = 0.5 * np.einsum("iab,ab->i", psi, P0)
    mean = r.xf + shift
    assert np.abs(u.second_mean - mean).max() <= 1e-12 * np.abs(mean).max()
    # the shift itself (well above the rounding of xf), to the rounding of xf + shift
    assert np.linalg.norm(shift[:3]) > 1e-3
    assert np.abs((u.second_mean - r.xf) - shift).max() <= 1e-12 * np.abs(mean).max() + 1e-10 * np.abs(shift).max()
    # Phi P Phi^T + 1/2 tr(Psi_i P Psi_j P): B_i = Psi_i P, tr(B_i B_j) = sum_ab (B_i)_ab (B_j)_ba
    b = np.einsum("iab,bc->iac", psi, P0)
    want = phi @ P0 @ phi.T + 0.5 * np.einsum("iab,jba->ij", b, b)
    assert_close_scaled(u.second_covariance, want, 1e-12, "second-order covariance")
    assert np.abs(u.second_covariance - want).max() <= 1e-12 * np.abs(want).max()
    # the second-order term is not negligible here, so the check above tests it
    assert np.abs(want - phi @ P0 @ phi.T).max() > 1e-6 * np.abs(want).max()
    # the first-order map of the same call is still Phi P0 Phi^T
    assert_close_scaled(u.first_covariance, phi @ P0 @ phi.T, 1e-12, "first-order covariance at order 2")


def _whitened(reference_mean, reference_covariance, mean):
    lower = np.linalg.cholesky(reference_covariance)
    return np.linalg.norm(np.linalg.solve(lower, mean - reference_mean))


def test_second_order_mean_is_closer_to_monte_carlo():
    # The seed orbit, 1 km / 1 m/s per axis, two revolutions: the cloud bends along the orbit, and
    # the STT's mean shift moves the mean towards the samples' (in the samples' own metric, so that
    # the long along-track spread does not hide the other directions).
    tof = 2.0 * SEED_PERIOD
    u = sens.uncertainty(
        "two_body", "hyperdual", SEED_X0, tof, P0_DIAG, monte_carlo=2000, seed=2006, sampler="variational"
    )
    assert (u.samples, u.failed) == (2000, 0)
    assert u.sampler == "variational"
    assert u.samples_xf.shape == (2000, 6)
    # the statistics are those of the returned final states
    assert np.abs(u.monte_carlo_mean - u.samples_xf.mean(axis=0)).max() <= 1e-12 * np.abs(u.monte_carlo_mean).max()
    assert_close_scaled(u.monte_carlo_covariance, np.cov(u.samples_xf, rowvar=False), 1e-10, "MC covariance")
    d1 = _whitened(u.monte_carlo_mean, u.monte_carlo_covariance, u.first_mean)
    d2 = _whitened(u.monte_carlo_mean, u.monte_carlo_covariance, u.second_mean)
    # the sampling noise of the Monte Carlo mean is about sqrt(6 / 2000) = 0.055 in these units
    assert d2 < d1, f"whitened distance to Monte Carlo: first {d1:.3g}, second {d2:.3g}"
    assert d2 < 0.5 * d1 and d1 > 0.3, f"first {d1:.3g}, second {d2:.3g}"
    # the same seed draws the same samples; another seed other ones
    again = sens.uncertainty(
        "two_body", "hyperdual", SEED_X0, tof, P0_DIAG, monte_carlo=2000, seed=2006, sampler="variational",
        keep_samples=False,
    )
    assert again.samples_xf is None and again.samples == 2000
    assert_bits_equal(again.monte_carlo_mean, u.monte_carlo_mean, "same seed")
    other = sens.uncertainty("two_body", "hyperdual", SEED_X0, tof, P0_DIAG, order=1, monte_carlo=20, seed=7,
                             threads=1)
    assert other.samples == 20 and other.second_mean is None and other.sampler is None
    assert not np.array_equal(other.samples_xf, u.samples_xf[:20])
    back = pickle.loads(pickle.dumps(u))
    assert_bits_equal(back.second_covariance, u.second_covariance, "pickled")
    assert "samples=2000" in repr(u)


@pytest.mark.parametrize(
    "covariance, message",
    [
        (np.eye(5), "covariance: expected 6 x 6 (the state dimension), but 5 x 5 was given"),
        (np.ones((6, 5)), "covariance: expected 6 x 6 (the state dimension), but 6 x 5 was given"),
        (np.ones(6), "covariance must have shape (6, 6) (the state of model 'two_body'"),
        (np.where(np.eye(6, k=1) > 0, 0.5, 0.0) + np.eye(6), "covariance: not symmetric: entry (1, 2) is 0.5"),
        (np.diag([1.0, 1.0, 1.0, 0.0, 1.0, 1.0]), "covariance: not positive definite"),
        (np.diag([1.0, -1.0, 1.0, 1.0, 1.0, 1.0]), "covariance: not positive definite"),
        (np.full((6, 6), 1.0), "covariance: not positive definite"),
        (np.where(np.eye(6, k=2) + np.eye(6, k=-2) > 0, np.nan, 0.0) + np.eye(6),
         "covariance: entry (1, 3) is nan; expected a finite number"),
        (np.eye(6).astype(complex), "covariance must hold real numbers"),
    ],
)
def test_bad_covariance_is_refused(covariance, message):
    with pytest.raises(ValueError, match="^" + re.escape(message)) as e:
        sens.uncertainty("two_body", "hyperdual", SEED_X0, 100.0, covariance, monte_carlo=10)
    assert isinstance(e.value, sens.InputError) and e.value.kind == "invalid_input"


def test_other_bad_input_and_the_process_stays_usable():
    with pytest.raises(sens.InputError, match="order must be 1 .STM. or 2"):
        sens.uncertainty("two_body", "variational", SEED_X0, 100.0, P0, order=0)
    with pytest.raises(sens.InputError, match="at least 2 samples, but 1 was given"):
        sens.uncertainty("two_body", "hyperdual", SEED_X0, 100.0, P0, monte_carlo=1)
    with pytest.raises(sens.InputError, match="seed must be >= 0"):
        sens.uncertainty("two_body", "hyperdual", SEED_X0, 100.0, P0, seed=-1)
    with pytest.raises(sens.InputError, match="seed must be below 2\\*\\*64"):
        sens.uncertainty("two_body", "hyperdual", SEED_X0, 100.0, P0, seed=2**64)
    with pytest.raises(sens.InputError, match="x0 must have shape"):
        sens.uncertainty("two_body", "hyperdual", SEED_X0[:5], 100.0, P0)
    with pytest.raises(sens.InputError, match="not_a_backend"):
        sens.uncertainty("two_body", "hyperdual", SEED_X0, 100.0, P0, sampler="not_a_backend")
    u = sens.uncertainty("two_body", "hyperdual", SEED_X0, 100.0, P0, monte_carlo=4)
    assert u.samples == 4 and u.second_covariance.shape == (6, 6)
