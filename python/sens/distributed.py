"""Ensembles across machines: sens.propagate_batch split over the workers of a Dask cluster.

    from dask.distributed import Client
    import sens.distributed
    client = Client("tcp://scheduler:8786")          # or Client(LocalCluster(...))
    batch = sens.distributed.propagate_batch(client, "two_body", "dual", X0, tof, chunk=500)

The rows are cut into chunks of `chunk` rows; each chunk is one Dask task that runs
sens.propagate_batch on a worker, which loads the model and the backend by name (or by absolute
path: the file must exist there), so every worker needs the sens package and the plugins
installed. The results are gathered in input order into one sens.BatchResult, equal bit for bit to
the local sens.propagate_batch of the same rows (each row is propagated on its own, the same way
on any worker). A chunk whose worker dies is rescheduled by Dask on another worker; a chunk that
raises is retried `retries` times and then reported, naming its rows. See docs/python.md for a
real cluster (`dask scheduler` / `dask worker`).
"""

from __future__ import annotations

import math
import re
import uuid

from . import _checks, _sens
from ._results import BatchResult

__all__ = ["propagate_batch"]


def _spec(obj) -> str:
    """What a worker loads a plugin by: the name, or the absolute path."""
    return obj.spec


EVENT_TOPIC = "sens.distributed"


def _run_chunk(model: str, backend: str, x0, t0, tof, params, controls, kwargs, first_row=0) -> BatchResult:
    """One chunk, on a worker. A failure is also logged to the scheduler's event log (topic
    EVENT_TOPIC: the chunk's first row and the error), one entry per try."""
    import sens  # noqa: PLC0415 (the worker's own import)

    try:
        return sens.propagate_batch(model, backend, x0, tof, t0=t0, params=params, controls=controls, **kwargs)
    except Exception as e:
        try:
            from distributed import get_worker  # noqa: PLC0415

            get_worker().log_event(EVENT_TOPIC, {"first_row": first_row, "rows": len(x0), "error": str(e)})
        except Exception:  # noqa: BLE001, S110 (not on a worker, or no scheduler: nothing to log to)
            pass
        raise


_ROW = re.compile(r"batch row (\d+): ")


def _global_rows(message: str, offset: int) -> str:
    """A chunk's "batch row k: " as the row of the whole batch."""
    return _ROW.sub(lambda mt: f"batch row {int(mt.group(1)) + offset}: ", message)


def _default_chunk(client, rows: int) -> int:
    """About four chunks per worker thread, so that a lost worker costs little and load balances."""
    try:
        threads = sum(client.nthreads().values())
    except Exception:  # noqa: BLE001 (a client without workers yet)
        threads = 1
    return max(1, math.ceil(rows / (4 * max(threads, 1))))


def propagate_batch(
    client,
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
    chunk=None,
    retries=1,
    threads=1,
) -> BatchResult:
    """sens.propagate_batch over the workers of `client` (a dask.distributed.Client).

    The arguments from model to max_steps are those of sens.propagate_batch and are checked here,
    before anything is sent, with the engine's own checks (every row, named by its index in X0).
    chunk: rows per task (default: about four tasks per worker thread). retries: how many times
    Dask reruns a chunk that raised (a chunk on a worker that died is rescheduled anyway); every failed
    try is logged to the scheduler's events, topic "sens.distributed" (client.get_events).
    threads: engine threads per task (default 1: the workers' threads run the chunks in parallel).

    Returns one sens.BatchResult in the order of X0; wall_seconds is the sum over the chunks. A
    chunk that still fails raises its error (InputError, EngineError, or RuntimeError for anything
    else), naming its rows."""
    m = _checks.model(model)
    b = _checks.backend(backend)
    x = _checks.real_array("X0", X0, (None, m.state_dim), _checks.state_note(m))
    rows = x.shape[0]
    pr = _checks.problem(m, t0, tof, order, rtol, atol, method, max_steps, params, controls, rows)
    t0s, tofs, p, u = pr.t0, pr.tof, pr.params, pr.controls
    kwargs = dict(
        order=pr.order,
        rtol=pr.rtol,
        atol=pr.atol,
        method=pr.method,
        wrt=_checks.wrt(wrt),
        times=_checks.times(times),
        options=_checks.options(options),
        max_steps=pr.max_steps,
        threads=_checks.integer("threads", threads, 0),
    )
    size = _default_chunk(client, rows) if chunk is None else _checks.integer("chunk", chunk, 1)
    retries = _checks.integer("retries", retries, 0)
    # The engine's checks of every row here, so that a bad row is named by its index in X0.
    _sens.check_batch(m, b, x, *pr, kwargs["wrt"], kwargs["times"], kwargs["options"])
    if rows == 0:
        return _run_chunk(_spec(m), _spec(b), x, t0s, tofs, p, u, kwargs)

    token = uuid.uuid4().hex[:12]
    bounds = [(a, min(a + size, rows)) for a in range(0, rows, size)]
    futures = [
        client.submit(
            _run_chunk,
            _spec(m),
            _spec(b),
            x[a:e],
            t0s[a:e],
            tofs[a:e],
            None if p is None else p[a:e],
            None if u is None else u[a:e],
            kwargs,
            a,
            key=f"sens-chunk-{token}-{k}",
            retries=retries,
            pure=False,
        )
        for k, (a, e) in enumerate(bounds)
    ]
    parts = []
    try:
        for k, (f, (a, e)) in enumerate(zip(futures, bounds)):
            try:
                parts.append(f.result())
            except Exception as exc:  # noqa: BLE001 (reported with the chunk's rows)
                tries = f" after {retries} retr{'y' if retries == 1 else 'ies'}" if retries else ""
                what = f"sens.distributed: chunk {k} (rows {a} to {e - 1} of {rows}) failed{tries}: "
                what += _global_rows(str(exc), a)
                if isinstance(exc, _sens.InputError):
                    err = _sens.InputError(what)
                    err.kind = getattr(exc, "kind", "invalid_input")
                elif isinstance(exc, _sens.EngineError):
                    err = _sens.EngineError(what)
                    err.kind = getattr(exc, "kind", "integration")
                else:
                    err = RuntimeError(what)
                raise err from exc
    finally:
        for f in futures:
            if not f.done():
                f.cancel()
    return BatchResult.concatenate(parts)
