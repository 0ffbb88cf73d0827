"""An Earth-Moon L1 planar Lyapunov orbit by a simple differential corrector.

docs/tutorials/periodic-orbit/README.md explains every step. Run it with Debian's Python and the
sens package on the path:

    PYTHONPATH=build/python /usr/bin/python3 docs/tutorials/periodic-orbit/periodic_orbit.py
"""

import math

import numpy as np

import sens

# [setup]
MODEL = sens.load_model("cr3bp")  # state x, y, z, vx, vy, vz (nondimensional); parameter mu
STATE = sens.load_backend("variational")  # at order 0: the state alone
STM = sens.load_backend("dual")  # at order 1: the state and the STM
MU = MODEL.params[0]["default"]  # Earth-Moon, 0.01215058560962404
# [/setup]


# [equations]
def acceleration(x, mu=MU):
    """(ax, ay) of the planar CR3BP at the state x: the model's equations of motion
    (models/include/sens/models/cr3bp.hpp), needed for the time derivative of the crossing."""
    r1 = math.hypot(x[0] + mu, x[1])
    r2 = math.hypot(x[0] - 1 + mu, x[1])
    ax = 2 * x[4] + x[0] - (1 - mu) * (x[0] + mu) / r1**3 - mu * (x[0] - 1 + mu) / r2**3
    ay = -2 * x[3] + x[1] - (1 - mu) * x[1] / r1**3 - mu * x[1] / r2**3
    return ax, ay


def l1_point(mu=MU):
    """x of L1, where the pseudo-potential's x-derivative vanishes between the primaries."""
    def dx(x):
        return x - (1 - mu) * (x + mu) / (x + mu) ** 3 - mu * (x - 1 + mu) / abs(x - 1 + mu) ** 3
    a, b = 0.5, 1 - mu - 1e-9
    for _ in range(100):  # bisection: dx(a) < 0 < dx(b)
        m = 0.5 * (a + b)
        a, b = (m, b) if dx(m) < 0 else (a, m)
    return 0.5 * (a + b)


def linear_guess(amplitude, mu=MU):
    """The initial state and half period of the linearised in-plane oscillation about L1 with
    x-amplitude `amplitude`: x = xL1 - A cos(w t), y = kappa A sin(w t)."""
    xl1 = l1_point(mu)
    g = 1 - mu - xl1  # distance from L1 to the Moon
    c2 = mu / g**3 + (1 - mu) / (1 - g) ** 3
    w = math.sqrt((2 - c2 + math.sqrt(9 * c2**2 - 8 * c2)) / 2)
    kappa = (w**2 + 1 + 2 * c2) / (2 * w)
    return np.array([xl1 - amplitude, 0.0, 0.0, 0.0, kappa * amplitude * w, 0.0]), math.pi / w
# [/equations]


# [crossing]
def crossing(x0, t_guess, samples=64):
    """The time of the first crossing of y = 0 downwards near t_guess: bracketed on an output grid
    of one propagation (times=), then refined by Newton's method on y(t), whose derivative is vy."""
    times = np.linspace(0.5 * t_guess, 1.5 * t_guess, samples)
    r = sens.propagate(MODEL, STATE, x0, times[-1], order=0, times=times)
    y = np.array([out.xf[1] for out in r.outputs])
    k = int(np.argmax(y < 0))  # the first sample below the axis
    if not y[k] < 0 < y[k - 1]:
        raise RuntimeError(f"no crossing of y = 0 between t = {times[0]} and {times[-1]}")
    t = times[k - 1] - y[k - 1] * (times[k] - times[k - 1]) / (y[k] - y[k - 1])
    for _ in range(20):
        xf = sens.propagate(MODEL, STATE, x0, t, order=0).xf
        dt = -xf[1] / xf[4]
        t += dt
        if abs(dt) <= 1e-14 * t:
            break
    return t
# [/crossing]


# [corrector]
def correct(x0, t_half, tolerance=1e-13, max_iterations=20):
    """Corrects vy0 and the half period so that the orbit crosses y = 0 perpendicularly at t_half:
    Newton's method on (y, vx)(t_half) = 0 with the STM's column of vy0 and the state's rates."""
    x0 = np.array(x0, dtype=float)
    for _ in range(max_iterations):
        r = sens.propagate(MODEL, STM, x0, t_half)
        xf, phi = r.xf, r.stm
        ax, _ = acceleration(xf)
        residual = np.array([xf[1], xf[3]])  # y and vx at the crossing
        jacobian = np.array([[phi[1, 4], xf[4]],  # d(y, vx) / d(vy0, t_half)
                             [phi[3, 4], ax]])
        dvy0, dt = np.linalg.solve(jacobian, -residual)
        x0[4] += dvy0
        t_half += dt
        if max(abs(dvy0), abs(dt)) < tolerance:
            return x0, t_half
    raise RuntimeError("the corrector did not converge")
# [/corrector]


# [continuation]
def lyapunov_orbit(x_start, first_amplitude=1e-3, step=2e-3):
    """The planar Lyapunov orbit through (x_start, 0) about L1 on the Earth's side: corrected first
    at a small amplitude from the linear guess, then step by step out to x_start, each orbit the
    guess of the next (vy0 scaled with the amplitude). Returns the initial state and the period."""
    xl1 = l1_point()
    x0, t_half = linear_guess(first_amplitude)
    targets = list(np.arange(xl1 - first_amplitude, x_start, -step)) + [x_start]
    for x in targets:
        x0[4] *= (xl1 - x) / (xl1 - x0[0])
        x0[0] = x
        t_half = crossing(x0, t_half)
        x0, t_half = correct(x0, t_half)
    return x0, 2 * t_half
# [/continuation]


# [main]
if __name__ == "__main__":
    x0, period = lyapunov_orbit(0.82)
    after = sens.propagate(MODEL, STATE, x0, period, order=0)
    monodromy = sens.propagate(MODEL, STM, x0, period).stm
    print(f"L1 at x = {l1_point():.12f}")
    print(f"x0 = {x0[0]}, vy0 = {x0[4]:.12f}, period T = {period:.12f}")
    print(f"periodicity residual max |x(T) - x0| = {np.max(np.abs(after.xf - x0)):.1e}")
    print(f"largest eigenvalue of the monodromy matrix: {max(abs(np.linalg.eigvals(monodromy))):.4g}")
# [/main]
