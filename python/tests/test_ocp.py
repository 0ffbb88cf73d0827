"""sens.ocp.solve: the orbit-raising problem as `sens ocp solve` solves it."""

import json
import os
import subprocess

import numpy as np
import pytest
from conftest import CLI

import sens

pytestmark = pytest.mark.skipif(not sens.ocp.available, reason="sens was built without IPOPT")


def test_orbit_raising_as_the_cli():
    sol = sens.ocp.solve("orbit_raising", 20)
    assert sol.converged, sol.status
    assert sol.states.shape == (21, 4) and sol.controls.shape == (21, 1) and sol.t.shape == (21,)
    assert sol.costates.shape == (21, 4)
    proc = subprocess.run([CLI, "ocp", "solve", "--problem", "orbit_raising", "--nodes", "20", "--json", "-"],
                          capture_output=True, text=True, check=True, timeout=300)
    cli = json.loads(proc.stdout)
    assert sol.objective == cli["objective"] and sol.iterations == cli["iterations"] and sol.status == cli["status"]
    assert np.array_equal(sol.states, np.array(cli["states"])) and np.array_equal(sol.t, np.array(cli["t"]))
    assert np.array_equal(sol.controls, np.array(cli["controls"]))
    assert sol.objective_name == cli["objective_name"] and sol.state_names == cli["state_names"]
    # warm start from the coarse solution converges to the same objective
    fine = sens.ocp.solve("orbit_raising", 30, warm_start=sol)
    assert fine.converged and abs(fine.objective - sol.objective) < 1e-3 * abs(sol.objective)
    assert np.all(np.diff(fine.t) > 0)


def test_bad_input():
    with pytest.raises(ValueError, match="unknown problem 'moon'"):
        sens.ocp.solve("moon", 20)
    with pytest.raises(ValueError, match="nodes must be >= 3"):
        sens.ocp.solve("orbit_raising", 2)
    with pytest.raises(ValueError):
        sens.ocp.solve("orbit_raising", 10, jacobian="magic")
    assert os.environ.get("SENS_TEST_HAVE_OCP", "ON") in ("ON", "OFF")
