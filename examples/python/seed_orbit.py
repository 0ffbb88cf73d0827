#!/usr/bin/env python3
"""The seed orbit with sens from Python: its STM and STT, a batch of perturbed states, and the
second-order uncertainty propagation against Monte Carlo, with a plot.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/seed_orbit.py --out /tmp/sens-example

The orbit is the GPU paper's Table 1 orbit (a = 8300 km, e = 0.49, i = 35 deg, raan = 20 deg,
argp = 9 deg, nu = 0) about the Earth (two_body, km and s). An initial uncertainty of 10 km in
position and 10 m/s in velocity is mapped through one revolution three ways:
  linear:        mean xf,                          covariance Phi P Phi^T
  second order:  mean xf + 1/2 Psi_i : P,          covariance Phi P Phi^T + 1/2 tr(Psi_i P Psi_l P)
  Monte Carlo:   propagate_batch of N samples (the state alone, order 0)
(Psi is the STT; the second-order formulas hold for a Gaussian initial spread.) A test runs this
script (python/tests/test_examples.py), so it cannot rot.
"""

import argparse
import os
import tempfile

import numpy as np

import sens

MU = 398600.4418  # km^3/s^2, the two_body default


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="folder for the plot (default: a new temporary folder)")
    ap.add_argument("--samples", type=int, default=4000, help="Monte Carlo samples (default 4000)")
    args = ap.parse_args()
    out = args.out or tempfile.mkdtemp(prefix="sens-example-")
    os.makedirs(out, exist_ok=True)

    model, exact = sens.load_model("two_body"), sens.load_backend("hyperdual")
    x0 = sens.elements_to_cartesian(8300, 0.49, 35, 20, 9, 0, mu=MU)
    period = 2 * np.pi * np.sqrt(8300.0**3 / MU)

    # 1. The STM and STT of one revolution.
    r = sens.propagate(model, exact, x0, period, order=2)
    np.set_printoptions(precision=5, linewidth=120)
    print(f"one revolution ({period:.1f} s, {r.steps} steps, {r.seconds * 1e3:.2f} ms)")
    print("STM d xf / d x0:")
    print(r.stm)
    print(f"det(STM) - 1 = {np.linalg.det(r.stm) - 1:.3e}  (a Hamiltonian flow preserves volume)")
    print(f"max |STT| = {np.abs(r.stt).max():.3e}")

    # 2. A batch of perturbed states, with their STMs: the first-order prediction of each.
    rng = np.random.default_rng(2024)
    sigma = np.array([10.0, 10.0, 10.0, 1e-2, 1e-2, 1e-2])  # 10 km, 10 m/s
    P = np.diag(sigma**2)
    dx = rng.normal(size=(args.samples, 6)) * sigma
    batch = sens.propagate_batch(model, "variational", x0 + dx, period, order=0)
    assert batch.ok.all(), batch.message[~batch.ok][:3]
    print(f"Monte Carlo: {len(batch)} propagations in {batch.wall_seconds:.2f} s (propagate_batch, every core)")
    few = sens.propagate_batch(model, exact, x0 + dx[:8], period, order=1)
    print(f"8 perturbed states with their STMs: det - 1 = {np.abs(np.linalg.det(few.stm) - 1).max():.2e} at most")

    # 3. Second-order uncertainty propagation against Monte Carlo.
    dev = batch.xf - r.xf
    mc_mean, mc_cov = dev.mean(axis=0), np.cov(dev, rowvar=False)
    lin_cov = r.stm @ P @ r.stm.T
    so_mean = 0.5 * np.einsum("ijk,jk->i", r.stt, P)
    SP = np.einsum("ijk,kl->ijl", r.stt, P)  # Psi_i P
    so_cov = lin_cov + 0.5 * np.einsum("ijk,lkj->il", SP, SP)
    se = np.sqrt(np.diag(mc_cov) / len(batch))  # standard error of the Monte Carlo mean
    print(f"{'component':>9} {'MC mean':>12} {'(+-1 se)':>10} {'2nd-order':>12} {'MC sigma':>12} {'linear':>12} "
          f"{'2nd-order':>12}")
    for i, name in enumerate(model.state_names):
        print(f"{name:>9} {mc_mean[i]:12.4e} {se[i]:10.2e} {so_mean[i]:12.4e} {np.sqrt(mc_cov[i, i]):12.4e} "
              f"{np.sqrt(lin_cov[i, i]):12.4e} {np.sqrt(so_cov[i, i]):12.4e}")
    err_lin = np.linalg.norm(lin_cov - mc_cov) / np.linalg.norm(mc_cov)
    err_so = np.linalg.norm(so_cov - mc_cov) / np.linalg.norm(mc_cov)
    print(f"covariance vs Monte Carlo (relative Frobenius): linear {err_lin:.3f}, second order {err_so:.3f}")

    # 4. The plot: final position deviations, Monte Carlo against the predicted means and 3-sigma
    # ellipses, in the x-y plane.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def ellipse(mean, cov, k=3.0):
        w, v = np.linalg.eigh(cov[:2, :2])
        a = np.linspace(0, 2 * np.pi, 200)
        return mean[:2, None] + k * v @ (np.sqrt(np.maximum(w, 0))[:, None] * np.array([np.cos(a), np.sin(a)]))

    fig, ax = plt.subplots(figsize=(7, 6))
    ax.scatter(dev[:, 0], dev[:, 1], s=2, alpha=0.3, color="0.5", label=f"Monte Carlo ({len(batch)})")
    e1, e2 = ellipse(np.zeros(6), lin_cov), ellipse(so_mean, so_cov)
    ax.plot(e1[0], e1[1], "b-", label="linear (STM) 3-sigma")
    ax.plot(e2[0], e2[1], "r--", label="second order (STT) 3-sigma")
    ax.plot(*mc_mean[:2], "kx", ms=10, label="Monte Carlo mean")
    ax.plot(*so_mean[:2], "r+", ms=12, label="second-order mean")
    ax.set_xlabel("x deviation after one revolution [km]")
    ax.set_ylabel("y deviation [km]")
    ax.set_title("seed orbit: 10 km, 10 m/s initial spread after one revolution")
    ax.legend(loc="best", fontsize=8)
    ax.set_aspect("equal", adjustable="datalim")
    path = os.path.join(out, "seed_orbit_uncertainty.png")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    print(f"plot: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
