"""The periodic-orbit tutorial (docs/tutorials/periodic-orbit): its script finds the orbit, the
orbit closes, and its initial velocity and period agree with an independent computation.

The reference is computed here without sens: a classical fourth-order Runge-Kutta integration in
plain Python floats of the same equations of motion (fixed steps; the crossing of y = 0 found by
Newton's method on the length of the last step), the initial velocity corrected by the secant
method on vx at the crossing, and the half period extrapolated from two step sizes (Richardson,
h^4). It shares nothing with sens but the equations."""

import importlib.util
import math
import os
import pathlib

import numpy as np

SOURCE = pathlib.Path(os.environ["SENS_TEST_SOURCE_DIR"])
SCRIPT = SOURCE / "docs" / "tutorials" / "periodic-orbit" / "periodic_orbit.py"
PAGE = SCRIPT.parent / "README.md"
MU = 0.01215058560962404  # the cr3bp model's default (Earth-Moon)


def load_tutorial():
    spec = importlib.util.spec_from_file_location("periodic_orbit", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def rhs(s):
    x, y, vx, vy = s
    r1 = math.sqrt((x + MU) ** 2 + y * y)
    r2 = math.sqrt((x - 1 + MU) ** 2 + y * y)
    k1, k2 = (1 - MU) / r1**3, MU / r2**3
    return (vx, vy, 2 * vy + x - k1 * (x + MU) - k2 * (x - 1 + MU), -2 * vx + y - (k1 + k2) * y)


def rk4_step(s, h):
    a = rhs(s)
    b = rhs(tuple(si + 0.5 * h * ai for si, ai in zip(s, a)))
    c = rhs(tuple(si + 0.5 * h * bi for si, bi in zip(s, b)))
    d = rhs(tuple(si + h * ci for si, ci in zip(s, c)))
    return tuple(si + h / 6 * (ai + 2 * bi + 2 * ci + di) for si, ai, bi, ci, di in zip(s, a, b, c, d))


def rk4_crossing(x0, vy0, h):
    """(t, state) at the first downward crossing of y = 0 after t = 0.5, with fixed steps h."""
    s, t = (x0, 0.0, 0.0, vy0), 0.0
    while True:
        n = rk4_step(s, h)
        if t > 0.5 and n[1] < 0:
            break
        s, t = n, t + h
    tau = h * s[1] / (s[1] - n[1])
    for _ in range(50):
        m = rk4_step(s, tau)
        d = -m[1] / m[3]
        tau += d
        if abs(d) < 1e-16:
            break
    return t + tau, rk4_step(s, tau)


def reference_orbit(x0, vy_guess, h=5e-4):
    """vy0 with vx = 0 at the crossing (secant method), and the period by Richardson extrapolation."""
    def vx_at_crossing(vy0):
        return rk4_crossing(x0, vy0, h)[1][2]

    a, b = vy_guess * (1 - 1e-4), vy_guess * (1 + 1e-4)
    fa, fb = vx_at_crossing(a), vx_at_crossing(b)
    for _ in range(30):
        a, fa, b = b, fb, b - fb * (b - a) / (fb - fa)
        fb = vx_at_crossing(b)
        if abs(b - a) < 1e-15:
            break
    coarse = rk4_crossing(x0, b, 2 * h)[0]
    fine = rk4_crossing(x0, b, h)[0]
    return b, 2 * (16 * fine - coarse) / 15


def test_the_orbit_closes_and_matches_an_independent_integration():
    tutorial = load_tutorial()
    x0, period = tutorial.lyapunov_orbit(0.82)
    assert x0[0] == 0.82 and x0[1] == x0[2] == x0[3] == x0[5] == 0.0

    after = tutorial.sens.propagate(tutorial.MODEL, tutorial.STATE, x0, period, order=0)
    residual = np.max(np.abs(after.xf - x0))
    print(f"vy0 = {x0[4]!r}, T = {period!r}, periodicity residual {residual:.2e}")
    assert residual < 1e-10

    vy_ref, period_ref = reference_orbit(0.82, x0[4])
    print(f"independent RK4: vy0 = {vy_ref!r}, T = {period_ref!r}")
    assert abs(x0[4] - vy_ref) < 1e-10
    assert abs(period - period_ref) < 1e-10 * period_ref


def test_the_page_reports_what_the_script_computes():
    tutorial = load_tutorial()
    x0, period = tutorial.lyapunov_orbit(0.82)
    page = PAGE.read_text()
    assert f"vy0 = {x0[4]:.12f}, period T = {period:.12f}" in page
    assert f"L1 at x = {tutorial.l1_point():.12f}" in page
