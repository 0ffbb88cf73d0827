"""Optimal control (ocp/, docs/ocp.md): the dual-number paper's shuttle re-entry and orbit raising,
flipped Radau pseudospectral transcription solved with IPOPT, as `sens ocp solve`.

    sol = sens.ocp.solve("orbit_raising", nodes=40)
    sol.t, sol.states, sol.controls, sol.costates, sol.objective
    finer = sens.ocp.solve("orbit_raising", nodes=80, warm_start=sol)

Available when sens was built with IPOPT (sens.ocp.available)."""

from __future__ import annotations

from . import _checks, _sens

available = bool(_sens.have_ocp)
OcpSolution = getattr(_sens, "OcpSolution", None)  # None without IPOPT

__all__ = ["OcpSolution", "available", "solve"]


def solve(
    problem,
    nodes,
    *,
    heating_limit=True,
    jacobian="dual",
    hessian="exact",
    ipopt=None,
    warm_start=None,
    warm_start_multipliers=True,
):
    """Solves "shuttle" or "orbit_raising" on `nodes` collocation points and returns an
    OcpSolution (t, tau, states, controls, costates as numpy arrays; status, converged, objective,
    iterations, discrepancy_mean / discrepancy_max).

    heating_limit: the shuttle's q <= 70 BTU/ft^2/s path constraint. jacobian: "dual", "cd3",
    "cd5", "cd7" or "complex-step". hessian: "exact" (hyper-dual numbers) or "lbfgs". ipopt: IPOPT
    options {KEY: VALUE}. warm_start: a previous OcpSolution (any node count). A solve that does
    not converge is returned with its status; bad input raises InputError."""
    if not available:
        raise _checks.refuse("sens was built without IPOPT (coinor-libipopt-dev): sens.ocp is not available",
                             "unsupported")
    if not isinstance(problem, str):
        raise _checks.refuse(f"problem must be 'shuttle' or 'orbit_raising', but {problem!r} was given")
    opts = _checks.options(ipopt)
    if warm_start is not None and not isinstance(warm_start, _sens.OcpSolution):
        raise _checks.refuse("warm_start must be a solution returned by sens.ocp.solve")
    return _sens.ocp_solve(problem, _checks.integer("nodes", nodes, 3), bool(heating_limit), str(jacobian),
                           str(hessian), opts, warm_start, bool(warm_start_multipliers))
