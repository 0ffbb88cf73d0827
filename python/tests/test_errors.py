"""Bad input from Python raises a clear exception (InputError, a ValueError, with the engine's
one-line message or one naming the argument) and leaves the process usable; a numerical failure
raises EngineError (a RuntimeError)."""

import numpy as np
import pytest
from conftest import SEED_X0

import sens

M = sens.load_model("two_body")
B = sens.load_backend("dual")

BAD = [
    # (what, call, kind, message)
    ("short state", lambda: sens.propagate(M, B, SEED_X0[:5], 100.0), "invalid_input",
     "x0 must have shape (6,) (the state of model 'two_body': x, y, z, vx, vy, vz), but has shape (5,)"),
    ("matrix state", lambda: sens.propagate(M, B, np.tile(SEED_X0, (2, 1)), 100.0), "invalid_input",
     "x0 must have shape (6,) (the state of model 'two_body': x, y, z, vx, vy, vz), but has shape (2, 6)"),
    ("complex dtype", lambda: sens.propagate(M, B, SEED_X0.astype(complex), 100.0), "invalid_input",
     "x0 must hold real numbers, but complex numbers (dtype complex128) were given"),
    ("string dtype", lambda: sens.propagate(M, B, ["1"] * 6, 100.0), "invalid_input",
     "x0 must hold real numbers, but an array of dtype <U1 was given"),
    ("bool dtype", lambda: sens.propagate(M, B, [True] * 6, 100.0), "invalid_input",
     "x0 must hold real numbers, but booleans (dtype bool) were given"),
    ("ragged", lambda: sens.propagate(M, B, [1.0, [2.0, 3.0]], 100.0), "invalid_input", None),
    ("NaN", lambda: sens.propagate(M, B, [7000.0, 0, 0, 0, np.nan, 0], 100.0), "invalid_input",
     "initial state component 4 must be finite, but a value of nan was given"),
    ("NaN tof", lambda: sens.propagate(M, B, SEED_X0, float("nan")), "invalid_input",
     "tof must be a finite time of flight, but a value of nan was given"),
    ("string tof", lambda: sens.propagate(M, B, SEED_X0, "100"), "invalid_input",
     "tof must be a real number, but str '100' was given"),
    ("unknown model", lambda: sens.propagate("no_such_model", B, SEED_X0, 100.0), "not_found",
     "unknown model 'no_such_model'; available: "),
    ("unknown backend", lambda: sens.propagate(M, "no_such_backend", SEED_X0, 100.0), "not_found",
     "unknown backend 'no_such_backend'; available: "),
    ("missing file", lambda: sens.load_model("/nonexistent/sens-model-x.so"), "plugin",
     "plugin file '/nonexistent/sens-model-x.so' does not exist"),
    ("unknown option", lambda: sens.propagate(M, "hyperdual", SEED_X0, 100.0, options={"colour": "red"}),
     "not_found", "backend 'hyperdual' has no option 'colour'"),
    ("bad option value", lambda: sens.propagate(M, "hyperdual", SEED_X0, 100.0, options={"mode": "bad"}),
     "invalid_input", "backend 'hyperdual': option mode must be one of vector|pairs, but 'bad' was given"),
    ("unsupported order", lambda: sens.propagate(M, B, SEED_X0, 100.0, order=2), "unsupported",
     "backend 'dual' does not compute order 2; it supports order 1"),
    ("order 3", lambda: sens.propagate(M, B, SEED_X0, 100.0, order=3), "invalid_input",
     "order must be 0 (state), 1 (+ STM) or 2 (+ STT), but 3 was given"),
    ("unknown parameter", lambda: sens.propagate(M, B, SEED_X0, 100.0, params={"g": 9.81}), "not_found",
     "model 'two_body' has no parameter 'g'; its parameters: mu"),
    ("parameter range", lambda: sens.propagate(M, B, SEED_X0, 100.0, params={"mu": -1.0}), "invalid_input",
     "parameter 'mu' of model 'two_body' must be a finite number in the (0, inf) range, but a value of -1 was "
     "given"),
    ("unknown wrt", lambda: sens.propagate(M, B, SEED_X0, 100.0, wrt="g"), "not_found", None),
    ("time outside", lambda: sens.propagate(M, B, SEED_X0, 100.0, times=[200.0]), "invalid_input",
     "output time 0 (200) must lie between t0 = 0 and tf = 100"),
    ("controls of a model without", lambda: sens.propagate(M, B, SEED_X0, 100.0, controls=[1.0]), "invalid_input",
     "model 'two_body' has no controls, but controls of shape (1,) were given"),
    ("zero tolerances", lambda: sens.propagate(M, B, SEED_X0, 100.0, rtol=0.0, atol=0.0), "invalid_input",
     "rtol and atol must not both be 0"),
    ("negative rtol", lambda: sens.propagate(M, B, SEED_X0, 100.0, rtol=-1e-12), "invalid_input",
     "rtol must be a finite number >= 0 (the relative tolerance), but a value of -1e-12 was given"),
    ("tof below resolution", lambda: sens.propagate(M, B, SEED_X0, 100.0, t0=1e20), "invalid_input",
     "tof = 100 is below the resolution of t0 = 1e+20"),
    ("not a model", lambda: sens.propagate(3, B, SEED_X0, 100.0), "invalid_input",
     "model must be a plugin name, a path to a .so file or a sens.Model, but a int was given"),
    ("batch NaN row", lambda: sens.propagate_batch(M, B, np.vstack([SEED_X0, [np.inf] * 6]), 100.0), "invalid_input",
     "batch row 1: initial state component 0 must be finite, but a value of inf was given"),
    ("batch 1-D", lambda: sens.propagate_batch(M, B, SEED_X0, 100.0), "invalid_input",
     "X0 must have shape (N, 6) (the state of model 'two_body': x, y, z, vx, vy, vz), but has shape (6,)"),
    ("batch tof rows", lambda: sens.propagate_batch(M, B, np.tile(SEED_X0, (3, 1)), [1.0, 2.0]), "invalid_input",
     "tof must have shape (3,), but has shape (2,)"),
    ("batch threads", lambda: sens.propagate_batch(M, B, np.tile(SEED_X0, (3, 1)), 1.0, threads=-1),
     "invalid_input", "threads must be >= 0, but -1 was given"),
]


@pytest.mark.parametrize("call,kind,message", [pytest.param(c, k, m, id=w) for w, c, k, m in BAD])
def test_bad_input(call, kind, message):
    with pytest.raises(ValueError) as e:
        call()
    assert isinstance(e.value, sens.InputError)
    assert e.value.kind == kind
    text = str(e.value)
    assert "\n" not in text
    if message is not None:
        assert text.startswith(message), text
    # and the process is still usable
    assert sens.propagate(M, B, SEED_X0, 100.0).ok


def test_numerical_failure_is_a_runtime_error():
    with pytest.raises(RuntimeError) as e:
        sens.propagate(M, B, np.zeros(6), 100.0)  # r = 0: the right-hand side is not finite
    assert isinstance(e.value, sens.EngineError)
    assert e.value.kind == "integration" and e.value.status == "non-finite"
    assert str(e.value).startswith("dual: the right-hand side or the sensitivities became non-finite")
    r = sens.propagate(M, B, np.zeros(6), 100.0, check=False)
    assert r.status == "non-finite" and not r.ok and r.message == str(e.value)
    assert sens.propagate(M, B, SEED_X0, 100.0).ok


def test_integers_and_float32_are_read_exactly():
    x = np.array([7000, 0, 0, 0, 7, 1])
    a = sens.propagate(M, B, x, 100)
    b = sens.propagate(M, B, x.astype(float), 100.0)
    assert np.array_equal(a.stm, b.stm)
    c = sens.propagate(M, B, x.astype(np.float32), 100.0)
    assert np.array_equal(c.stm, b.stm)


def test_results_are_read_only():
    r = sens.propagate(M, B, SEED_X0, 100.0)
    with pytest.raises(ValueError):
        r.stm[0, 0] = 1.0
