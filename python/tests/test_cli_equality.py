"""The package's results are the CLI's, bit for bit: every CPU backend, every order it computes,
with controls, with parameter derivatives and with output times (`sens propagate --json -` run as
a subprocess with an argv list)."""

import numpy as np
import pytest
from conftest import SEED_PERIOD, SEED_X0, assert_bits_equal, cli_json, floats

import sens

PLUGINS = sens.plugins()["backends"]
CPU = sorted(n for n, info in PLUGINS.items() if "error" not in info and n != "cuda")
TOF = 0.3 * SEED_PERIOD
# Options with more than one code path: each value is its own case.
VARIANTS = {
    "hyperdual": [{"mode": "vector"}, {"mode": "pairs"}],
    "variational": [{"rhs": "directional"}, {"rhs": "explicit"}],
    "finite-difference": [{}, {"stencil": 7, "mesh": "adaptive"}],
    "complex-step": [{"step": 1e-25}],
    "parallel": [{"threads": 2}],
}


def compare(py: dict, cli: dict, where: str = ""):
    """Every key of the CLI's JSON, floats by their bits, but `seconds` and the text of `diagnostics`
    (wall times)."""
    assert set(py) == set(cli), f"{where}: keys {sorted(set(py) ^ set(cli))} differ"
    for k, v in cli.items():
        if k == "seconds":
            continue
        if k == "diagnostics":
            assert len(py[k]) == len(v), f"{where}{k}: {py[k]!r} != {v!r}"
            continue
        w = py[k]
        if k == "outputs":
            assert len(w) == len(v)
            for i, (a, b) in enumerate(zip(w, v)):
                compare(a, b, f"{where}outputs[{i}].")
        elif isinstance(v, list) and v and not isinstance(np.ravel(v)[0], str):
            assert_bits_equal(w, v, where + k)
        elif isinstance(v, float):
            assert_bits_equal(w, v, where + k)
        else:
            assert w == v, f"{where}{k}: {w!r} != {v!r}"


def option_args(options):
    return [a for k, v in options.items() for a in ("--option", f"{k}={v}")]


def cases():
    for name in CPU:
        for options in VARIANTS.get(name, [{}]):
            for order in PLUGINS[name]["orders"]:
                yield pytest.param(name, order, options, id=f"{name}-order{order}-{options or 'defaults'}")


@pytest.mark.parametrize("backend,order,options", list(cases()))
def test_two_body_seed_orbit(backend, order, options):
    cli = cli_json("propagate", "--model", "two_body", "--backend", backend, "--order", str(order), "--state",
                   floats(SEED_X0), "--tof", repr(TOF), *option_args(options))
    r = sens.propagate("two_body", backend, SEED_X0, TOF, order=order, options=options)
    compare(r.to_dict(), cli)
    assert r.xf.shape == (6,)
    if order >= 1:
        assert r.stm.shape == (6, 6)
    if order == 2:
        assert r.stt.shape == (6, 6, 6)


@pytest.mark.parametrize("backend", CPU)
def test_controls_and_parameters(backend):
    """orbit_raising (n = 4, m = 1): dxf_du, a parameter set by name, t0 != 0, other tolerances."""
    order = max(PLUGINS[backend]["orders"])
    x0, u = [1.0, 0.0, 0.0, 1.0], [0.3]
    cli = cli_json("propagate", "--model", "orbit_raising", "--backend", backend, "--order", str(order), "--state",
                   floats(x0), "--control", floats(u), "--tof", "2.5", "--t0", "0.25", "--rtol", "1e-12", "--atol",
                   "1e-13", "--param", "thrust=0.02")
    r = sens.propagate("orbit_raising", backend, x0, 2.5, t0=0.25, order=order, controls=u, params={"thrust": 0.02},
                       rtol=1e-12, atol=1e-13)
    compare(r.to_dict(), cli)
    assert r.dxf_du.shape == (4, 1)


@pytest.mark.parametrize("backend", [n for n in CPU if PLUGINS[n]["parameters"]])
def test_wrt(backend):
    order = max(PLUGINS[backend]["orders"])
    cli = cli_json("propagate", "--model", "two_body", "--backend", backend, "--order", str(order), "--state",
                   floats(SEED_X0), "--tof", repr(TOF), "--wrt", "mu")
    r = sens.propagate("two_body", backend, SEED_X0, TOF, order=order, wrt="mu")
    compare(r.to_dict(), cli)
    assert r.dxf_dp.shape == (6, 1)


@pytest.mark.parametrize("backend", [n for n in CPU if PLUGINS[n]["times"]])
def test_times(backend):
    order = max(PLUGINS[backend]["orders"])
    times = [0.1 * TOF, 0.5 * TOF, TOF]
    cli = cli_json("propagate", "--model", "two_body", "--backend", backend, "--order", str(order), "--state",
                   floats(SEED_X0), "--tof", repr(TOF), "--times", floats(times))
    r = sens.propagate("two_body", backend, SEED_X0, TOF, order=order, times=times)
    compare(r.to_dict(), cli)
    assert [o.t for o in r.outputs] == times


def test_elements_as_the_cli_reads_them():
    """--elements and sens.elements_to_cartesian give the same state, hence the same result."""
    cli = cli_json("propagate", "--model", "two_body", "--backend", "dual", "--elements",
                   "a=8300,e=0.49,i=35,raan=20,argp=9,nu=0", "--tof", "1000")
    assert_bits_equal(SEED_X0, cli["x0"], "x0")
    compare(sens.propagate("two_body", "dual", SEED_X0, 1000.0).to_dict(), cli)


def test_a_plugin_by_path_and_a_loaded_object():
    m = sens.load_model("two_body")
    b = sens.load_backend(PLUGINS["hyperdual"]["path"])
    cli = cli_json("propagate", "--model", m.path, "--backend", b.path, "--order", "2", "--state", floats(SEED_X0),
                   "--tof", repr(TOF))
    compare(sens.propagate(m, b, SEED_X0, TOF, order=2).to_dict(), cli)


@pytest.mark.parametrize("backend", [n for n in CPU if n in ("dual", "hyperdual", "variational", "parallel")])
def test_method_verner98(backend):
    """method="verner98" is the CLI's --method verner98 bit for bit, and not the default method's run."""
    order = max(PLUGINS[backend]["orders"])
    cli = cli_json("propagate", "--model", "two_body", "--backend", backend, "--order", str(order), "--state",
                   floats(SEED_X0), "--tof", repr(TOF), "--method", "verner98")
    r = sens.propagate("two_body", backend, SEED_X0, TOF, order=order, method="verner98")
    compare(r.to_dict(), cli)
    default = sens.propagate("two_body", backend, SEED_X0, TOF, order=order)
    assert r.steps != default.steps


def test_methods_and_a_bad_method():
    assert sens.methods() == ["rk87", "verner98"]
    with pytest.raises(sens.InputError, match="method must be one of rk87, verner98, but 'rk45' was given"):
        sens.propagate("two_body", "dual", SEED_X0, TOF, method="rk45")
    with pytest.raises(sens.InputError, match="method must be a string"):
        sens.propagate("two_body", "dual", SEED_X0, TOF, method=1)
    batch = sens.propagate_batch("two_body", "dual", np.stack([SEED_X0, SEED_X0]), TOF, method="verner98")
    single = sens.propagate("two_body", "dual", SEED_X0, TOF, method="verner98")
    assert_bits_equal(batch.stm[1], single.stm, "batch stm")
