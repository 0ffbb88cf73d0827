"""Shared helpers of the sens Python tests (run through ctest: python/CMakeLists.txt sets
PYTHONPATH to build/python, SENS_TEST_CLI to the built `sens` and SENS_PLUGIN_PATH to empty, so
that the build tree's plugins are the ones found)."""

import json
import os
import subprocess

import numpy as np
import pytest

import sens

SOURCE_DIR = os.environ.get("SENS_TEST_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("SENS_TEST_CLI", os.path.join(SOURCE_DIR, "build", "bin", "sens"))

MU_EARTH = 398600.4418
# The GPU paper's Table 1 orbit (a = 8300 km, e = 0.49, i = 35 deg, raan = 20, argp = 9, nu = 0).
SEED_X0 = sens.elements_to_cartesian(8300, 0.49, 35, 20, 9, 0, mu=MU_EARTH)
SEED_PERIOD = 2 * np.pi * np.sqrt(8300.0**3 / MU_EARTH)


def cli_json(*args: str) -> dict:
    """`sens propagate ... --json -` (or validate), parsed; argv list, no shell."""
    proc = subprocess.run([CLI, *args, "--json", "-"], capture_output=True, text=True, check=False, timeout=300)
    assert proc.returncode in (0, 2), f"{CLI} {' '.join(args)}: {proc.stderr}"
    return json.loads(proc.stdout)


def floats(values) -> str:
    """A CLI list that reads back to exactly these doubles (repr is the shortest round trip)."""
    return ",".join(repr(float(v)) for v in np.ravel(values))


def bits(a) -> np.ndarray:
    """The IEEE bit patterns, so that equality also tells -0.0 from 0.0 (NaN never appears)."""
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64)).view(np.uint64)


def assert_bits_equal(a, b, what=""):
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    diff = bits(a) != bits(b)
    if diff.any():
        i = np.unravel_index(np.argmax(diff), a.shape)
        pytest.fail(f"{what}: {diff.sum()} entries differ, first at {i}: {a[i]!r} != {b[i]!r}")


@pytest.fixture(scope="session")
def backends_here():
    """The CPU backends on the search path (cuda needs a GPU; its batch is tested by its own suite)."""
    names = [n for n, info in sens.plugins()["backends"].items() if "error" not in info and n != "cuda"]
    assert {"dual", "hyperdual", "variational"} <= set(names)
    return sorted(names)
