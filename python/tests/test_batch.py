"""propagate_batch is a loop of single propagations, bit for bit, row by row; a failing row is
reported in its status and does not stop the others."""

import numpy as np
import pytest
from conftest import SEED_PERIOD, SEED_X0, assert_bits_equal

import sens

TOF = 0.2 * SEED_PERIOD
RNG = np.random.default_rng(13)
X0 = SEED_X0 + np.concatenate([RNG.normal(0, 1.0, (24, 3)), RNG.normal(0, 1e-3, (24, 3))], axis=1)
FIELDS = ("xf", "stm", "stt", "dxf_du", "dxf_dp", "d2xf_dz2")


def assert_rows_equal(batch, singles):
    assert len(batch) == len(singles)
    for i, r in enumerate(singles):
        for k in FIELDS:
            a, b = getattr(r, k), getattr(batch, k)
            assert (a is None) == (b is None), k
            if a is not None:
                assert_bits_equal(b[i], a, f"row {i} {k}")
        assert batch.steps[i] == r.steps and batch.rejected_steps[i] == r.rejected_steps
        assert batch.rhs_evaluations[i] == r.rhs_evaluations
        assert batch.status[i] == r.status and batch.t_end[i] == r.t_end and batch.tf[i] == r.tf


@pytest.mark.parametrize("backend,order", [("dual", 1), ("hyperdual", 2), ("variational", 0), ("parallel", 2)])
def test_batch_equals_a_loop(backend, order):
    m, b = sens.load_model("two_body"), sens.load_backend(backend)
    batch = sens.propagate_batch(m, b, X0, TOF, order=order, threads=2)
    singles = [sens.propagate(m, b, x, TOF, order=order) for x in X0]
    assert_rows_equal(batch, singles)
    assert batch.xf.shape == (24, 6)
    if order >= 1:
        assert batch.stm.shape == (24, 6, 6)
    if order == 2:
        assert batch.stt.shape == (24, 6, 6, 6)
    assert batch.ok.all() and len(batch.failed) == 0
    # row access gives the single result
    assert_bits_equal(batch[5].stm if order else batch[5].xf, singles[5].stm if order else singles[5].xf)


def test_per_row_times_parameters_and_controls():
    x0 = np.array([[1.0, 0.0, 0.0, 1.0]] * 6) + np.linspace(0, 0.05, 6)[:, None]
    tof = np.linspace(0.5, 3.0, 6)
    t0 = np.linspace(0.0, 1.0, 6)
    thrust = np.linspace(0.005, 0.03, 6)
    u = np.linspace(-0.5, 0.5, 6)[:, None]
    batch = sens.propagate_batch("orbit_raising", "hyperdual", x0, tof, t0=t0, order=2, params={"thrust": thrust},
                                 controls=u, wrt=["mu"], threads=1)
    singles = [
        sens.propagate("orbit_raising", "hyperdual", x0[i], tof[i], t0=t0[i], order=2, params={"thrust": thrust[i]},
                       controls=u[i], wrt=["mu"]) for i in range(6)
    ]
    assert_rows_equal(batch, singles)
    assert batch.dxf_du.shape == (6, 4, 1) and batch.dxf_dp.shape == (6, 4, 1)
    assert batch.d2xf_dz2.shape == (6, 4, 6, 6)
    # one control for every row, and the parameters as an (N, P) array
    p = np.array([[0.01, 1.0]] * 6)
    a = sens.propagate_batch("orbit_raising", "dual", x0, 1.0, controls=[0.2], params=p)
    b = sens.propagate_batch("orbit_raising", "dual", x0, 1.0, controls=np.full((6, 1), 0.2))
    assert_bits_equal(a.stm, b.stm)


def test_thread_counts_agree():
    a = sens.propagate_batch("two_body", "dual", X0, TOF, threads=1)
    b = sens.propagate_batch("two_body", "dual", X0, TOF, threads=3)
    c = sens.propagate_batch("two_body", "dual", X0, TOF)  # every core
    assert_bits_equal(a.stm, b.stm)
    assert_bits_equal(a.stm, c.stm)


def test_a_failing_row_is_its_status():
    tof = np.full(len(X0), TOF)
    tof[7] = 400 * SEED_PERIOD  # runs out of steps
    batch = sens.propagate_batch("two_body", "dual", X0, tof, max_steps=3000)
    assert list(batch.failed) == [7]
    assert batch.status[7] == "too many steps"
    assert "3000" in batch.message[7] or "steps" in batch.message[7]
    assert batch.ok.sum() == len(X0) - 1
    assert batch.t_end[7] < batch.tf[7]
    singles = [sens.propagate("two_body", "dual", x, t, max_steps=3000, check=False) for x, t in zip(X0, tof)]
    assert_rows_equal(batch, singles)
    # the single propagation raises, with the same one-line message and the partial result
    with pytest.raises(RuntimeError) as e:
        sens.propagate("two_body", "dual", X0[7], tof[7], max_steps=3000)
    assert str(e.value) == batch.message[7]
    assert isinstance(e.value, sens.EngineError) and e.value.status == "too many steps"
    assert e.value.result.t_end == batch.t_end[7]


def test_empty_batch():
    batch = sens.propagate_batch("two_body", "dual", np.zeros((0, 6)), 1.0)
    assert len(batch) == 0 and batch.stm.shape == (0, 6, 6)


def test_concatenate_and_pickle():
    import pickle

    a = sens.propagate_batch("two_body", "dual", X0[:10], TOF)
    b = sens.propagate_batch("two_body", "dual", X0[10:], TOF)
    whole = sens.propagate_batch("two_body", "dual", X0, TOF)
    joined = pickle.loads(pickle.dumps(sens.BatchResult.concatenate([a, b])))
    assert_bits_equal(joined.stm, whole.stm)
    assert list(joined.status) == list(whole.status)
    assert_bits_equal(joined.x0, X0)


@pytest.mark.parametrize("backend", ["parallel", "finite-difference", "hyperdual"])
def test_failures_of_backends_without_partial_derivatives(backend):
    """parallel returns no partial state on failure, finite-difference no partial STM: None in a
    single result, NaN in the batch's rows, and the other rows are untouched."""
    r = sens.propagate("two_body", backend, SEED_X0, 400 * SEED_PERIOD, max_steps=500, check=False)
    assert r.status == "too many steps" and r.message.startswith(f"{backend}: too many steps")
    batch = sens.propagate_batch("two_body", backend, X0[:3], [400 * SEED_PERIOD, TOF, TOF], max_steps=500)
    assert list(batch.status) == ["too many steps", "success", "success"]
    for k in ("xf", "stm"):
        single = getattr(r, k)
        if single is None:
            assert np.isnan(getattr(batch, k)[0]).all()
        assert not np.isnan(getattr(batch, k)[1:]).any()
    assert batch[0].status == "too many steps"


def test_output_times_in_a_batch():
    times = [0.25 * TOF, 0.5 * TOF, TOF]
    batch = sens.propagate_batch("two_body", "hyperdual", X0[:5], TOF, order=2, times=times)
    assert batch.outputs["xf"].shape == (5, 3, 6) and batch.outputs["stt"].shape == (5, 3, 6, 6, 6)
    assert list(batch.outputs["t"]) == times
    for i in range(5):
        single = sens.propagate("two_body", "hyperdual", X0[i], TOF, order=2, times=times)
        for k, o in enumerate(single.outputs):
            assert_bits_equal(batch.outputs["stm"][i, k], o.stm, f"row {i} output {k} stm")
            assert_bits_equal(batch.outputs["stt"][i, k], o.stt, f"row {i} output {k} stt")
        assert [o.t for o in batch[i].outputs] == times
        assert_bits_equal(batch[i].outputs[1].xf, single.outputs[1].xf)
    with pytest.raises(ValueError, match="batch row 0: output time 0"):
        sens.propagate_batch("two_body", "dual", X0[:2], TOF, times=[2 * TOF])
