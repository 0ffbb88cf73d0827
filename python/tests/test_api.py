"""The package's surface: plugins(), loaded objects (reused, pickled), result shapes and fields,
docstrings, and Ctrl-C during a long propagation."""

import os
import pickle
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from conftest import SEED_PERIOD, SEED_X0, assert_bits_equal

import sens


def test_plugins_lists_models_and_backends():
    p = sens.plugins()
    assert {"two_body", "orbit_raising", "cr3bp"} <= set(p["models"])
    tb = p["models"]["two_body"]
    assert tb["state_dim"] == 6 and tb["control_dim"] == 0
    assert tb["state_names"] == ["x", "y", "z", "vx", "vy", "vz"]
    assert tb["params"][0]["name"] == "mu" and tb["params"][0]["default"] == 398600.4418
    hd = p["backends"]["hyperdual"]
    assert hd["orders"] == [1, 2] and hd["exact"]
    assert [o["name"] for o in hd["options"]] == ["mode"]
    assert p["backends"]["variational"]["orders"] == [0, 1, 2]
    assert os.path.isfile(hd["path"])
    assert p["search_path"]


def test_loaded_objects_are_reusable_and_pickle_by_spec():
    m, b = sens.load_model("two_body"), sens.load_backend("hyperdual")
    assert (m.name, m.state_dim, m.control_dim, m.layout) == ("two_body", 6, 0, "cartesian_mu")
    assert b.orders == [1, 2] and b.computes(2) and not b.computes(0)
    assert m.spec == "two_body"
    r1 = sens.propagate(m, b, SEED_X0, 500.0, order=2)
    r2 = sens.propagate(m, b, SEED_X0, 500.0, order=2)
    assert_bits_equal(r1.stt, r2.stt)
    m2, b2 = pickle.loads(pickle.dumps((m, b)))
    assert m2.name == "two_body" and b2.name == "hyperdual"
    by_path = sens.load_backend(b.path)
    assert by_path.spec == os.path.abspath(b.path)
    assert pickle.loads(pickle.dumps(by_path)).path == b.path
    assert "two_body" in repr(m) and "hyperdual" in repr(b)


def test_result_fields():
    r = sens.propagate("two_body", "variational", SEED_X0, 0.25 * SEED_PERIOD, order=2, record_mesh=True)
    assert r.ok and r.status == "success" and r.message == ""
    assert r.xf.shape == (6,) and r.stm.shape == (6, 6) and r.stt.shape == (6, 6, 6)
    assert r.dxf_du is None and r.dxf_dp is None and r.d2xf_dz2 is None
    assert r.steps > 0 and r.rhs_evaluations > 0 and r.seconds >= 0 and r.t_end == r.tf
    assert len(r.mesh_t) == r.steps
    assert np.allclose(r.stt, np.swapaxes(r.stt, 1, 2), rtol=0, atol=1e-12 * np.abs(r.stt).max())
    # the Hamiltonian flow's STM has determinant 1
    assert abs(np.linalg.det(r.stm) - 1.0) < 1e-9
    r0 = sens.propagate("two_body", "variational", SEED_X0, 100.0, order=0)
    assert r0.stm is None and r0.stt is None
    assert_bits_equal(r0.xf, sens.propagate("two_body", "variational", SEED_X0, 100.0, order=2).xf)
    d = r.to_dict()
    assert d["stm"] == r.stm.tolist() and d["model"] == "two_body" and d["backend"] == "variational"


def test_stm_predicts_a_perturbed_propagation():
    tof = 0.3 * SEED_PERIOD
    r = sens.propagate("two_body", "hyperdual", SEED_X0, tof, order=2)
    dx = np.array([1e-2, -2e-2, 1e-2, 1e-5, 2e-5, -1e-5])
    truth = sens.propagate("two_body", "variational", SEED_X0 + dx, tof, order=0).xf - r.xf
    first = r.stm @ dx
    second = first + 0.5 * np.einsum("ijk,j,k->i", r.stt, dx, dx)
    assert np.linalg.norm(second - truth) < 0.1 * np.linalg.norm(first - truth)


def test_controls_wrt_and_times():
    r = sens.propagate("orbit_raising", "hyperdual", [1.0, 0.0, 0.0, 1.0], 2.0, order=2, controls=[0.1],
                       wrt=["thrust"], times=[0.5, 1.0])
    assert r.dxf_du.shape == (4, 1) and r.dxf_dp.shape == (4, 1) and r.d2xf_dz2.shape == (4, 6, 6)
    assert [o.t for o in r.outputs] == [0.5, 1.0]
    assert r.outputs[0].stm.shape == (4, 4) and r.outputs[1].stt.shape == (4, 4, 4)
    assert r.wrt == ["thrust"]


def test_docstrings_and_stubs():
    for f in (sens.propagate, sens.propagate_batch, sens.validate, sens.plugins, sens.load_model):
        assert f.__doc__ and len(f.__doc__) > 40
    assert "x0" in sens.propagate.__doc__ and "threads" in sens.propagate_batch.__doc__
    stubs = os.path.join(os.path.dirname(sens.__file__), "__init__.pyi")
    text = open(stubs).read()
    for name in sens.__all__:
        assert name in text, name
    assert issubclass(sens.InputError, ValueError) and issubclass(sens.EngineError, RuntimeError)


def test_plugin_path_from_the_environment(tmp_path):
    """SENS_PLUGIN_PATH is read at each call, first on the search path, as for the CLI."""
    src = sens.load_model("two_body").path
    os.symlink(src, tmp_path / "sens-model-two_body.so")
    old = os.environ.get("SENS_PLUGIN_PATH")
    os.environ["SENS_PLUGIN_PATH"] = str(tmp_path)
    try:
        assert sens.load_model("two_body").path == str(tmp_path / "sens-model-two_body.so")
    finally:
        if old is None:
            del os.environ["SENS_PLUGIN_PATH"]
        else:
            os.environ["SENS_PLUGIN_PATH"] = old
    assert sens.load_model("two_body").path == src


def _interrupt_after(seconds):
    t = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
    t.start()
    return t


def test_ctrl_c_stops_a_long_propagation():
    m, b = sens.load_model("two_body"), sens.load_backend("dual")
    start = time.monotonic()
    _interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        sens.propagate(m, b, SEED_X0, 1e5 * SEED_PERIOD)  # minutes of work
    assert time.monotonic() - start < 5
    _interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        sens.propagate_batch(m, b, np.tile(SEED_X0, (400, 1)), 30 * SEED_PERIOD, threads=1)
    assert time.monotonic() - start < 10
    assert sens.propagate(m, b, SEED_X0, 100.0).ok


def test_the_gil_is_released():
    """While a batch runs in one thread, Python code runs in another: the largest pause of the main
    thread's loop is a small part of the batch's time (it would be all of it with the GIL held)."""
    m, b = sens.load_model("two_body"), sens.load_backend("dual")
    X = np.tile(SEED_X0, (300, 1))
    worker = threading.Thread(target=lambda: sens.propagate_batch(m, b, X, 10 * SEED_PERIOD, threads=1))
    t0 = time.perf_counter()
    worker.start()
    last, gap = t0, 0.0
    while worker.is_alive():
        now = time.perf_counter()
        gap = max(gap, now - last)
        last = now
        time.sleep(0.001)
    worker.join()
    total = time.perf_counter() - t0
    assert total > 0.2, "the batch is too short to tell"
    assert gap < 0.5 * total, (gap, total)


def test_import_in_a_fresh_interpreter():
    out = subprocess.run([sys.executable, "-c", "import sens; print(sens.__version__, sens.abi_version)"],
                         capture_output=True, text=True, check=True)
    assert out.stdout.split()[0] == sens.__version__
