"""What sens returns: Result (one propagation), BatchResult (many), Validation (a comparison),
Uncertainty (a Gaussian mapped through a propagation).

The arrays are numpy float64 arrays in the engine's layout: stm[i, j] = d xf_i / d x0_j,
stt[i, j, k] = d2 xf_i / dx0_j dx0_k, dxf_du[i, j] = d xf_i / d u_j, dxf_dp[i, j] = d xf_i / d
p_wrt[j], d2xf_dz2[i, j, k] over z = (x0, u, p_wrt). A quantity that was not computed (the STM at
order 0, dxf_du of a model without controls) is None. Every class here pickles (Dask sends them
between processes).
"""

from __future__ import annotations

import numpy as np

_DERIVATIVES = ("stm", "stt", "dxf_du", "dxf_dp", "d2xf_dz2")


def _readonly(a):
    if isinstance(a, np.ndarray):
        a.flags.writeable = False
    return a


class Output:
    """The state and its derivatives at one of the output times (propagate(..., times=...))."""

    __slots__ = ("t", "xf") + _DERIVATIVES

    def __init__(self, d: dict):
        self.t = d["t"]
        self.xf = _readonly(d.get("xf"))
        for k in _DERIVATIVES:
            setattr(self, k, _readonly(d.get(k)))

    def __getstate__(self):
        return {k: getattr(self, k) for k in self.__slots__}

    def __setstate__(self, state):
        for k, v in state.items():
            setattr(self, k, v)

    def __repr__(self):
        return f"<sens.Output t={self.t!r}>"


class Result:
    """One propagation: `xf` (n,), `stm` (n, n), `stt` (n, n, n), `dxf_du` (n, m), `dxf_dp` (n, q),
    `d2xf_dz2` (n, w, w), `outputs` (one sens.Output per requested time), and `steps`,
    `rejected_steps`, `rhs_evaluations`, `seconds` (the propagation alone), `status` ("success",
    "step-size underflow", "too many steps", "non-finite", "cancelled"), `message` (empty on
    success), `t_end` (where the integration stopped), `t0`, `tf`, `order`, `model`, `backend`,
    `x0`, `wrt`, `diagnostics`. The arrays are read-only."""

    def __init__(self, d: dict, model: str, backend: str, x0: np.ndarray):
        self.model = model
        self.backend = backend
        self.x0 = _readonly(np.array(x0, dtype=np.float64))
        self.order = d["order"]
        self.status = d["status"]
        self.message = d["message"]
        self.t_end = d["t_end"]
        self.t0 = d["t0"]
        self.tf = d["tf"]
        self.n, self.m, self.q = d["n"], d["m"], d["q"]
        self.wrt = list(d["wrt"])
        self.xf = _readonly(d.get("xf"))  # None when a failed propagation reached no state
        for k in _DERIVATIVES:
            setattr(self, k, _readonly(d.get(k)))
        self.outputs = [Output(o) for o in d.get("outputs", [])]
        self.steps = d["steps"]
        self.rejected_steps = d["rejected_steps"]
        self.rhs_evaluations = d["rhs_evaluations"]
        self.seconds = d["seconds"]
        self.diagnostics = list(d.get("diagnostics", []))
        self.mesh_t = _readonly(d.get("mesh_t"))
        self.mesh_h = _readonly(d.get("mesh_h"))

    @property
    def ok(self) -> bool:
        """Whether the propagation succeeded (status == "success")."""
        return self.status == "success"

    def to_dict(self) -> dict:
        """The result as the CLI's `propagate --json` object (lists of floats, same keys)."""
        j = {"model": self.model, "backend": self.backend, "order": self.order, "status": self.status}
        if not self.ok:
            j["message"] = self.message
            j["t_end"] = self.t_end
        j.update({"t0": self.t0, "tf": self.tf, "x0": self.x0.tolist()})
        if self.wrt:
            j["wrt"] = list(self.wrt)

        def arrays(src, dst):
            dst["xf"] = [] if src.xf is None else src.xf.tolist()
            for k in _DERIVATIVES:
                v = getattr(src, k)
                if v is not None:
                    dst[k] = v.tolist()

        arrays(self, j)
        if self.outputs:
            j["outputs"] = []
            for o in self.outputs:
                jo = {"t": o.t}
                arrays(o, jo)
                j["outputs"].append(jo)
        j.update(
            {
                "steps": self.steps,
                "rejected_steps": self.rejected_steps,
                "rhs_evaluations": self.rhs_evaluations,
                "seconds": self.seconds,
            }
        )
        if self.diagnostics:
            j["diagnostics"] = list(self.diagnostics)
        return j

    def __repr__(self):
        parts = [f"model={self.model!r}", f"backend={self.backend!r}", f"order={self.order}", f"status={self.status!r}"]
        parts.append(f"steps={self.steps}")
        return f"<sens.Result {' '.join(parts)}>"


class BatchResult:
    """Many propagations, row i from X0[i]: `xf` (N, n), `stm` (N, n, n), `stt` (N, n, n, n),
    `dxf_du` (N, n, m), `dxf_dp` (N, n, q), `d2xf_dz2` (N, n, w, w); per row `status` (array of
    str), `ok` (bool), `message`, `t_end`, `t0`, `tf`, `steps`, `rejected_steps`,
    `rhs_evaluations`, `seconds`. A row that failed holds NaN where it computed nothing (see its
    status and message). `outputs` (with times=...): {"t": (T,), "xf": (N, T, n), "stm": (N, T, n, n),
    ...}, else None. `wall_seconds` is the wall time of the whole batch. `batch[i]` is row i as a
    sens.Result; len(batch) is N."""

    _ROW_ARRAYS = ("xf",) + _DERIVATIVES
    _ROW_COLUMNS = ("t_end", "t0", "tf", "steps", "rejected_steps", "rhs_evaluations", "seconds")

    def __init__(self, d: dict, model: str, backend: str, x0: np.ndarray):
        self.model = model
        self.backend = backend
        self.x0 = np.array(x0, dtype=np.float64)
        self.order = d["order"]
        self.n, self.m, self.q = d["n"], d["m"], d["q"]
        self.wrt = list(d["wrt"])
        for k in self._ROW_ARRAYS:
            setattr(self, k, d.get(k))
        for k in self._ROW_COLUMNS:
            setattr(self, k, np.asarray(d[k]))
        self.status = np.array(d["status"], dtype=str)
        self.message = np.array(d["message"], dtype=str)
        self.diagnostics = [list(x) for x in d.get("diagnostics", [[]] * len(self.status))]
        self.outputs = d.get("outputs")
        self.wall_seconds = d.get("wall_seconds", 0.0)

    @property
    def ok(self) -> np.ndarray:
        """Per row, whether it succeeded."""
        return self.status == "success"

    @property
    def failed(self) -> np.ndarray:
        """The indices of the rows that did not succeed."""
        return np.flatnonzero(~self.ok)

    def __len__(self):
        return len(self.status)

    def __getitem__(self, i: int) -> Result:
        i = range(len(self))[i]
        d = {k: getattr(self, k) for k in ("order", "n", "m", "q", "wrt")}
        for k in self._ROW_ARRAYS:
            v = getattr(self, k)
            d[k] = None if v is None else v[i].copy()
        for k in self._ROW_COLUMNS:
            d[k] = getattr(self, k)[i].item()
        d["status"] = str(self.status[i])
        d["message"] = str(self.message[i])
        d["diagnostics"] = self.diagnostics[i]
        if self.outputs is not None:
            d["outputs"] = [
                dict({"t": float(t)}, **{k: v[i, j].copy() for k, v in self.outputs.items() if k != "t"})
                for j, t in enumerate(self.outputs["t"])
            ]
        return Result(d, self.model, self.backend, self.x0[i])

    @classmethod
    def concatenate(cls, parts: list[BatchResult]) -> BatchResult:
        """The rows of several batches of one problem, in order (sens.distributed gathers chunks)."""
        if not parts:
            raise ValueError("nothing to concatenate")
        first = parts[0]
        d = {k: getattr(first, k) for k in ("order", "n", "m", "q", "wrt")}
        for k in cls._ROW_ARRAYS:
            v = getattr(first, k)
            d[k] = None if v is None else np.concatenate([getattr(p, k) for p in parts])
        for k in cls._ROW_COLUMNS:
            d[k] = np.concatenate([getattr(p, k) for p in parts])
        d["status"] = [s for p in parts for s in p.status.tolist()]
        d["message"] = [s for p in parts for s in p.message.tolist()]
        d["diagnostics"] = [x for p in parts for x in p.diagnostics]
        if first.outputs is not None:
            d["outputs"] = {
                k: v if k == "t" else np.concatenate([p.outputs[k] for p in parts]) for k, v in first.outputs.items()
            }
        d["wall_seconds"] = sum(p.wall_seconds for p in parts)
        return cls(d, first.model, first.backend, np.concatenate([p.x0 for p in parts]))

    def __repr__(self):
        bad = len(self.failed)
        return (
            f"<sens.BatchResult model={self.model!r} backend={self.backend!r} order={self.order} rows={len(self)}"
            f" failed={bad}>"
        )


class Uncertainty:
    """A Gaussian N(x0, covariance) mapped through a propagation (sens.uncertainty).

    `nominal`: the mean's propagation, a sens.Result (as sens.propagate returns it, with its
    `stm` and, at order 2, `stt`). `first_mean` (n,) and `first_covariance` (n, n): the first-order
    map (xf, Phi P0 Phi^T); `second_mean`, `second_covariance`: the second-order map (Park and
    Scheeres 2006), None at order 1; `monte_carlo_mean`, `monte_carlo_covariance`: the sample mean
    and unbiased covariance of the samples' final states, None without samples. `samples`: how many
    samples propagated successfully (the statistics are theirs), `failed`: how many did not;
    `samples_xf` (samples, n): their final states (None without samples or with
    keep_samples=False). `model`, `backend`, `sampler` (None: the backend), `order`, `x0`,
    `covariance` (P0). The arrays are read-only."""

    _GAUSSIANS = ("first", "second", "monte_carlo")

    def __init__(self, d: dict, model: str, backend: str, x0: np.ndarray, covariance: np.ndarray, sampler=None):
        self.model = model
        self.backend = backend
        self.sampler = sampler
        self.x0 = _readonly(np.array(x0, dtype=np.float64))
        self.covariance = _readonly(np.array(covariance, dtype=np.float64))
        self.nominal = Result(d["nominal"], model, backend, x0)
        self.order = self.nominal.order
        for g in self._GAUSSIANS:
            setattr(self, f"{g}_mean", _readonly(d.get(f"{g}_mean")))
            setattr(self, f"{g}_covariance", _readonly(d.get(f"{g}_covariance")))
        self.samples = int(d["samples"])
        self.failed = int(d["failed"])
        self.samples_xf = _readonly(d.get("samples_xf"))

    def __repr__(self):
        return (
            f"<sens.Uncertainty model={self.model!r} backend={self.backend!r} order={self.order}"
            f" samples={self.samples} failed={self.failed}>"
        )


class Validation:
    """Several backends on one problem, compared with a reference (sens.validate).

    `rows`: one dict per backend, in the order given, with `backend`, `status` ("reference", "ok",
    "mismatch", "approximation", "unavailable", "failed"), `exact`, `pass`, `order` (None when it
    did not run), `seconds`, `steps`, the max relative differences `xf`, `stm`, `stt`, `dxf_du`
    from the reference (None where not compared), `compared`, `beyond_tolerance`, `message` and
    `lineage` (how its derivatives are computed, "" for a backend sens does not know).
    `reference` is the reference backend's name (None when none ran), `reference_note` why it is
    worth comparing with (its lineage and which backends share it), `passed` whether every row
    passes, as the CLI's exit status 0. `report[name]` is the row of that backend."""

    def __init__(self, d: dict):
        self.model = d["model"]
        self.order = d["order"]
        self.tolerance = d["tolerance"]
        self.rows = list(d["backends"])
        self.reference_index = d["reference"]
        self.reference = None if d["reference"] is None else self.rows[d["reference"]]["backend"]
        self.reference_note = d.get("reference_note", "")
        self.passed = bool(d["pass"])

    def __getitem__(self, backend: str) -> dict:
        for r in self.rows:
            if r["backend"] == backend:
                return r
        raise KeyError(backend)

    def __bool__(self):
        return self.passed

    def table(self) -> str:
        """The comparison as text, in the layout of `sens validate`."""

        def cell(v):
            return f"{v:12.3e}" if v is not None else f"{'-':>12}"

        lines = [f"model {self.model}  order {self.order}  reference {self.reference}  tolerance {self.tolerance:g}"]
        if self.reference_note:
            lines.append(f"reference {self.reference}: {self.reference_note}")
        lines.append(f"{'backend':<20} {'order':>5} {'seconds':>10} {'steps':>7} {'xf':>12} {'stm':>12} {'stt':>12}  status")
        for r in self.rows:
            ran = r["order"] is not None
            status = r["status"] + (f": {r['message']}" if r["message"] else "")
            lines.append(
                f"{r['backend']:<20} {r['order'] if ran else '-':>5} "
                f"{format(r['seconds'], '.4f') if ran else '-':>10} {r['steps'] if ran else '-':>7} "
                f"{cell(r['xf'])} {cell(r['stm'])} {cell(r['stt'])}  {status}"
            )
        return "\n".join(lines) + "\n"

    def __repr__(self):
        return f"<sens.Validation model={self.model!r} reference={self.reference!r} passed={self.passed}>"
