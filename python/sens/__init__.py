"""sens: sensitivities (STM, STT) of trajectories with interchangeable derivative backends.

    import numpy as np, sens
    x0 = sens.elements_to_cartesian(8300, 0.49, 35, 20, 9, 0, mu=398600.4418)   # the GPU paper's orbit
    r = sens.propagate("two_body", "hyperdual", x0, 367200.0, order=2)
    r.xf, r.stm, r.stt                                                           # (6,), (6, 6), (6, 6, 6)
    b = sens.propagate_batch("two_body", "dual", x0 + 1e-3 * np.random.randn(1000, 6), 3600.0)
    b.stm.shape, b.status                                                        # (1000, 6, 6), (1000,)
    u = sens.uncertainty("two_body", "hyperdual", x0, 3600.0, np.diag([1, 1, 1, 1e-6, 1e-6, 1e-6]))
    u.second_mean, u.second_covariance                                           # (6,), (6, 6)

Models and backends are plugins, found as the `sens` command-line tool finds them
(SENS_PLUGIN_PATH, the build tree, the install prefix): pass their names ("two_body",
"variational"), paths to their .so files, or objects loaded once with load_model / load_backend
(faster in a loop). The results are bit for bit those of `sens propagate --json` for the same
problem. Bad input raises InputError (a ValueError), a numerical failure EngineError (a
RuntimeError), each with the engine's one-line message; in a batch, a failing row is reported in
its status instead. See docs/python.md.
"""

from __future__ import annotations

import numpy as np

from . import _checks, _sens, ocp
from ._results import BatchResult, Output, Result, Uncertainty, Validation
from ._sens import Backend, EngineError, InputError, Model
from .build import build_model

__version__ = _sens.__version__
abi_version = _sens.abi_version

__all__ = [
    "Backend",
    "BatchResult",
    "EngineError",
    "InputError",
    "Model",
    "Output",
    "Result",
    "Uncertainty",
    "Validation",
    "build_model",
    "elements_to_cartesian",
    "load_backend",
    "load_model",
    "methods",
    "ocp",
    "plugins",
    "propagate",
    "propagate_batch",
    "uncertainty",
    "validate",
]


def load_model(name_or_path) -> Model:
    """Loads a model plugin by name ("two_body") or path ("./sens-model-my.so"); reuse the object
    across calls. Raises InputError for an unknown name (listing those available) or a file that is
    not a sens model plugin of this ABI."""
    return _checks.model(name_or_path)


def load_backend(name_or_path) -> Backend:
    """Loads a backend plugin by name ("hyperdual") or path; reuse the object across calls."""
    return _checks.backend(name_or_path)


def methods() -> list[str]:
    """The names of the integration methods, the default ("rk87") first; method= takes one."""
    return _sens.methods()


def plugins() -> dict:
    """The plugins on the search path, each loaded to describe it.

    Returns {"models": {name: info}, "backends": {name: info}, "search_path": [...],
    "shadowed": [...], "problems": [...]}. A model's info has path, description, state_dim,
    control_dim, state_names, state_units, control_names, control_units and params (name,
    default, unit, description, min, max); a backend's has path, description, orders, exact,
    options (name, default, description), parameters and times. A plugin that fails to load has
    "error" instead of the details; files that are not sens plugins are in "problems"."""
    scan = _sens.scan()
    out = {
        "models": {},
        "backends": {},
        "search_path": scan["search_path"],
        "shadowed": scan["shadowed"],
        "problems": scan["problems"],
    }
    for p in scan["plugins"]:
        info = dict(p)
        try:
            if p["kind"] == "model":
                m = _sens.load_model(p["path"])
                info.update(
                    state_dim=m.state_dim,
                    control_dim=m.control_dim,
                    state_names=m.state_names,
                    state_units=m.state_units,
                    control_names=m.control_names,
                    control_units=m.control_units,
                    params=m.params,
                    layout=m.layout,
                    output_names=m.output_names,
                )
            else:
                b = _sens.load_backend(p["path"])
                info.update(orders=b.orders, exact=b.exact, options=b.options, parameters=b.parameters, times=b.times)
        except (InputError, EngineError) as e:
            info["error"] = str(e)
        out["models" if p["kind"] == "model" else "backends"][p["name"]] = info
    return out


def elements_to_cartesian(a, e, i, raan, argp, nu, *, mu, degrees=True) -> np.ndarray:
    """Classical orbital elements to Cartesian (r, v), as the CLI's --elements (angles in degrees
    unless degrees=False; mu in the model's units, e.g. 398600.4418 km^3/s^2 for two_body)."""
    vals = [_checks.real_scalar(n, v) for n, v in zip(("a", "e", "i", "raan", "argp", "nu"), (a, e, i, raan, argp, nu))]
    return np.array(_sens.elements_to_cartesian(*vals, _checks.real_scalar("mu", mu), bool(degrees)))


def propagate(
    model,
    backend,
    x0,
    tof,
    *,
    order=1,
    t0=0.0,
    rtol=1e-14,
    atol=1e-14,
    method="rk87",
    params=None,
    controls=None,
    wrt=None,
    times=None,
    options=None,
    max_steps=None,
    check=True,
    record_mesh=False,
) -> Result:
    """Propagates x0 from t0 to t0 + tof with `backend` and returns a sens.Result.

    model, backend: names, paths to .so files, or objects from load_model / load_backend.
    x0: the initial state, shape (n,). tof: the time of flight (negative: backwards).
    order: 0 the state, 1 + STM (and dxf_du for a model with controls), 2 + STT.
    rtol, atol: the integrator's tolerances. method: the Runge-Kutta pair, "rk87" (Prince-Dormand
    RK8(7)13M, the default) or "verner98" (Verner's 9(8)); sens.methods() lists them. params: the model's parameters, a dict {name: value}
    over the defaults or all of them as an array. controls: constant controls, shape (m,).
    wrt: parameter names to differentiate with respect to (dxf_dp). times: output times between t0
    and t0 + tof (Result.outputs). options: backend options {KEY: VALUE}. max_steps: the limit on
    accepted + rejected steps (default 50 000 000). record_mesh: fill Result.mesh_t / mesh_h.

    Raises InputError (a ValueError) for bad input, and EngineError (a RuntimeError) for a
    numerical failure (step-size underflow, too many steps, non-finite values) unless
    check=False, which returns the partial result with its status instead. The GIL is released
    while it runs; Ctrl-C stops it."""
    m = _checks.model(model)
    b = _checks.backend(backend)
    x = _checks.real_array("x0", x0, (m.state_dim,), _checks.state_note(m))
    d = _sens.propagate(
        m,
        b,
        x,
        *_checks.problem(m, t0, tof, order, rtol, atol, method, max_steps, params, controls),
        _checks.wrt(wrt),
        _checks.times(times),
        _checks.options(options),
        bool(record_mesh),
    )
    r = Result(d, m.name, b.name, x)
    if check and not r.ok:
        err = EngineError(r.message)
        err.kind = "cancelled" if r.status == "cancelled" else "integration"
        err.status = r.status
        err.t_end = r.t_end
        err.result = r
        raise err
    return r


def propagate_batch(
    model,
    backend,
    X0,
    tof,
    *,
    order=1,
    t0=0.0,
    rtol=1e-14,
    atol=1e-14,
    method="rk87",
    params=None,
    controls=None,
    wrt=None,
    times=None,
    options=None,
    max_steps=None,
    threads=0,
) -> BatchResult:
    """Propagates every row of X0 (shape (N, n)) and returns a sens.BatchResult whose arrays have a
    leading N axis, with one status per row.

    The engine's batch (sens::propagate_batch): a pool of `threads` CPU threads (0: every core),
    or the backend's own batch method where it has one (the GPU batch of "cuda"), with the GIL
    released. tof and t0: one value for all rows or one per row, shape (N,). params: as in
    propagate, where a dict value or the array may also have one row per state ((N,) / (N, P)).
    controls: (m,) for all rows or (N, m). times: output times (T,) for every row, each within the
    row's [t0, t0 + tof]: BatchResult.outputs holds {"t": (T,), "xf": (N, T, n), "stm": (N, T, n, n),
    ...}. The other arguments are those of propagate.

    Bad input raises InputError before anything runs, naming the row; a numerical failure of a row
    is that row's status and message and does not stop the others."""
    m = _checks.model(model)
    b = _checks.backend(backend)
    x = _checks.real_array("X0", X0, (None, m.state_dim), _checks.state_note(m))
    rows = x.shape[0]
    d = _sens.propagate_batch(
        m,
        b,
        x,
        *_checks.problem(m, t0, tof, order, rtol, atol, method, max_steps, params, controls, rows),
        _checks.wrt(wrt),
        _checks.times(times),
        _checks.options(options),
        _checks.integer("threads", threads, 0),
    )
    return BatchResult(d, m.name, b.name, x)


def uncertainty(
    model,
    backend,
    x0,
    tof,
    covariance,
    *,
    order=2,
    t0=0.0,
    rtol=1e-14,
    atol=1e-14,
    method="rk87",
    params=None,
    controls=None,
    options=None,
    max_steps=None,
    monte_carlo=0,
    seed=1,
    threads=0,
    sampler=None,
    keep_samples=True,
) -> Uncertainty:
    """Maps the Gaussian N(x0, covariance) through the propagation from t0 to t0 + tof
    (sens::propagate_uncertainty) and returns a sens.Uncertainty.

    The mean x0 is propagated with `backend` at `order` (1: the STM, 2: the STM and the STT), as
    propagate does (Uncertainty.nominal is that sens.Result), and the covariance P0 (n, n) is
    mapped to first order, mean xf and covariance Phi P0 Phi^T, and at order 2 also to second order
    (Park and Scheeres 2006): mean xf + 1/2 Psi_iab P0_ab, covariance Phi P0 Phi^T + 1/2
    tr(Psi_i P0 Psi_j P0). monte_carlo: that many draws of N(x0, P0) (from a std::mt19937_64
    seeded with `seed`, the same on every platform), propagated as one batch on `threads` threads
    (0: every core) by `sampler` (a backend; None: `backend`) at its lowest order, for their
    sample mean and covariance; keep_samples: also return their final states. The other arguments
    are those of propagate.

    Raises InputError (a ValueError) for bad input, the covariance's with the engine's message (not
    n x n, not finite, not symmetric, not positive definite), and EngineError (a RuntimeError) when
    the mean's propagation fails or fewer than two samples succeed. The GIL is released while it
    runs; Ctrl-C stops it."""
    m = _checks.model(model)
    b = _checks.backend(backend)
    s = None if sampler is None else _checks.backend(sampler)
    x = _checks.real_array("x0", x0, (m.state_dim,), _checks.state_note(m))
    n = m.state_dim
    p0 = _checks.real_array("covariance", covariance)
    if p0.ndim != 2:  # an n x n of the wrong size is the engine's to refuse, with its message
        raise _checks.refuse(
            f"covariance must have shape ({n}, {n}){_checks.state_note(m)}, but has shape {_checks._shape_text(p0.shape)}"
        )
    seed = _checks.integer("seed", seed, 0)
    if seed >= 2**64:
        raise _checks.refuse(f"seed must be below 2**64 (a std::mt19937_64 seed), but {seed} was given")
    d = _sens.uncertainty(
        m,
        b,
        x,
        *_checks.problem(m, t0, tof, order, rtol, atol, method, max_steps, params, controls),
        _checks.options(options),
        p0,
        _checks.integer("monte_carlo", monte_carlo, 0),
        seed,
        _checks.integer("threads", threads, 0),
        s,
        bool(keep_samples),
    )
    return Uncertainty(d, m.name, b.name, x, p0, None if s is None else s.name)


def validate(
    model,
    backends,
    x0,
    tof,
    *,
    order=1,
    t0=0.0,
    rtol=1e-14,
    atol=1e-14,
    method="rk87",
    params=None,
    controls=None,
    options=None,
    max_steps=None,
    tolerance=1e-12,
) -> Validation:
    """Runs several backends on one problem and compares them with a reference, as
    `sens validate` (sens::validate_backends); returns a sens.Validation.

    backends: "all" (every backend found, variational first; one that cannot run here or does not
    load is a row marked unavailable / failed), or a list of names, paths or Backend objects (each
    must load and run). options: {KEY: VALUE} for every backend that declares KEY, and
    {"BACKEND.KEY": VALUE} for one backend. tolerance: the largest accepted max relative
    difference of an exact backend."""
    m = _checks.model(model)
    x = _checks.real_array("x0", x0, (m.state_dim,), _checks.state_note(m))
    tol = _checks.real_scalar("tolerance", tolerance)
    if not tol > 0:
        raise _checks.refuse(f"tolerance must be positive, but {tolerance!r} was given")
    skip = isinstance(backends, str) and backends == "all"
    wanted = []  # (name, Backend or None, load error)
    if skip:
        found = [p for p in _sens.scan()["plugins"] if p["kind"] == "backend"]
        found.sort(key=lambda p: p["name"] != "variational")  # stable: variational first
        if not found:
            raise _checks.refuse("no backend plugins were found on the search path", "not_found")
        for p in found:
            try:
                wanted.append((p["name"], _sens.load_backend(p["path"]), ""))
            except (InputError, EngineError) as e:
                wanted.append((p["name"], None, str(e)))
    else:
        if isinstance(backends, (str, Backend)):
            backends = [backends]
        for item in backends:
            bk = _checks.backend(item)
            wanted.append((bk.name, bk, ""))
        if not wanted:
            raise _checks.refuse("backends is empty; give at least one backend, or 'all'")
    loaded = [bk for _, bk, _ in wanted if bk is not None]
    if not loaded:
        raise _checks.refuse("none of the backends could be loaded", "plugin")
    d = _sens.validate(
        m,
        loaded,
        x,
        *_checks.problem(m, t0, tof, order, rtol, atol, method, max_steps, params, controls),
        _checks.options(options),
        tol,
        skip,
    )
    # The backends that did not load, as failed rows in their places (as the CLI does).
    ran = iter(enumerate(d["backends"]))
    rows, reference = [], None
    for name, bk, error in wanted:
        if bk is None:
            row = dict.fromkeys(("order", "seconds", "steps", "xf", "stm", "stt", "dxf_du"))
            row.update(backend=name, status="failed", exact=True, compared=[], beyond_tolerance=[], message=error,
                       lineage="")
            row["pass"] = False
            rows.append(row)
            d["pass"] = False
            continue
        k, row = next(ran)
        if k == d["reference"]:
            reference = len(rows)
        rows.append(row)
    d["backends"] = rows
    d["reference"] = reference
    return Validation(d)
