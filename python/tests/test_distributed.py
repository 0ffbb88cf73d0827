"""sens.distributed on a real dask.distributed.LocalCluster with two worker processes: the results
equal the local batch bit for bit; a worker killed in the middle of a run costs nothing but time;
a chunk that keeps failing is reported, naming its rows."""

import os
import signal
import threading
import time

import numpy as np
import pytest
from conftest import SEED_PERIOD, SEED_X0, assert_bits_equal

import sens

distributed = pytest.importorskip("distributed")
import sens.distributed  # noqa: E402

# tornado, under distributed 2022.12, warns about its own event loop handling
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")

ROWS = 10_000
TOF = 0.05 * SEED_PERIOD
RNG = np.random.default_rng(7)
X0 = SEED_X0 + np.concatenate([RNG.normal(0, 1.0, (ROWS, 3)), RNG.normal(0, 1e-3, (ROWS, 3))], axis=1)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=40)
    c = distributed.Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()


def assert_batches_equal(a, b):
    assert len(a) == len(b)
    for k in ("xf", "stm", "stt", "dxf_du", "dxf_dp"):
        x, y = getattr(a, k), getattr(b, k)
        assert (x is None) == (y is None), k
        if x is not None:
            assert_bits_equal(x, y, k)
    assert list(a.status) == list(b.status)
    assert np.array_equal(a.steps, b.steps) and np.array_equal(a.rhs_evaluations, b.rhs_evaluations)
    assert_bits_equal(a.x0, b.x0, "x0")


def test_ten_thousand_rows_equal_the_local_batch(client):
    local = sens.propagate_batch("two_body", "dual", X0, TOF, threads=2)
    remote = sens.distributed.propagate_batch(client, "two_body", "dual", X0, TOF, chunk=1000)
    assert_batches_equal(remote, local)
    assert remote.ok.all()


def test_loaded_objects_order_two_and_per_row_values(client):
    m, b = sens.load_model("two_body"), sens.load_backend(sens.load_backend("hyperdual").path)  # by path
    x = X0[:300]
    tof = np.linspace(0.01, 0.1, 300) * SEED_PERIOD
    local = sens.propagate_batch(m, b, x, tof, order=2, params={"mu": np.linspace(398600.0, 398601.0, 300)})
    remote = sens.distributed.propagate_batch(client, m, b, x, tof, order=2,
                                              params={"mu": np.linspace(398600.0, 398601.0, 300)}, chunk=70)
    assert_batches_equal(remote, local)


def test_a_killed_worker_loses_no_row(client):
    """Kill one worker process while chunks are running: Dask reruns its chunk elsewhere (the nanny
    starts a new worker) and every row comes back, equal to the local batch."""
    rows = 4000
    x, tof = X0[:rows], 0.25 * SEED_PERIOD  # about a second of work per worker on this machine
    local = sens.propagate_batch("two_body", "dual", x, tof, threads=2)
    pids = client.run(os.getpid)  # worker address -> pid
    out, errors = {}, []

    def run():
        try:
            out["batch"] = sens.distributed.propagate_batch(client, "two_body", "dual", x, tof, chunk=100, retries=1)
        except Exception as e:  # noqa: BLE001
            errors.append(e)

    th = threading.Thread(target=run)
    th.start()
    # wait until some chunks are running and some are done, then kill the worker running one
    deadline = time.monotonic() + 60
    victim = None
    while time.monotonic() < deadline and victim is None:
        processing = client.processing()
        busy = [w for w, keys in processing.items() if any(str(k).startswith("sens-chunk-") for k in keys)]
        done = sum(1 for k in client.who_has() if str(k).startswith("sens-chunk-"))
        if busy and done >= 2:
            victim = busy[0]
        else:
            time.sleep(0.02)
    assert victim is not None, "no chunk ran"
    killed_while_running = th.is_alive()
    os.kill(pids[victim], signal.SIGKILL)
    th.join(timeout=300)
    assert not th.is_alive()
    assert not errors, errors
    assert killed_while_running
    assert_batches_equal(out["batch"], local)
    # the cluster has two workers again (the nanny restarted the killed one)
    client.wait_for_workers(2, timeout=60)


def test_bad_input_is_refused_before_anything_is_sent(client):
    x = X0[:50].copy()
    x[37, 4] = np.nan
    with pytest.raises(ValueError) as e:
        sens.distributed.propagate_batch(client, "two_body", "dual", x, TOF, chunk=10)
    assert str(e.value) == "batch row 37: initial state component 4 must be finite, but a value of nan was given"
    with pytest.raises(ValueError, match="backend 'hyperdual' has no option 'colour'"):
        sens.distributed.propagate_batch(client, "two_body", "hyperdual", X0[:5], TOF, options={"colour": 1})


def test_a_chunk_that_keeps_failing_is_reported(client):
    """An option value that the backend refuses only when it runs: every try of the chunk raises;
    after its retry the error names the chunk's rows."""
    with pytest.raises(ValueError) as e:
        sens.distributed.propagate_batch(client, "two_body", "hyperdual", X0[:40], TOF, options={"mode": "bad"},
                                         chunk=20, retries=1)
    text = str(e.value)
    assert text.startswith("sens.distributed: chunk 0 (rows 0 to 19 of 40) failed after 1 retry: batch row 0: ")
    # chunk 0 was tried twice, the first try and its retry, as its workers logged them (the events
    # reach the scheduler asynchronously)
    deadline = time.monotonic() + 10
    while True:
        events = client.get_events(sens.distributed.EVENT_TOPIC)
        tries = [msg for _, msg in events if "vector|pairs" in msg["error"] and msg["first_row"] == 0]
        if len(tries) >= 2 or time.monotonic() > deadline:
            break
        time.sleep(0.1)
    assert len(tries) == 2, tries
    assert "option mode must be one of vector|pairs, but 'bad' was given" in text
    assert isinstance(e.value, sens.InputError)


def test_output_times_across_chunks(client):
    times = [0.5 * TOF, TOF]
    local = sens.propagate_batch("two_body", "dual", X0[:120], TOF, times=times)
    remote = sens.distributed.propagate_batch(client, "two_body", "dual", X0[:120], TOF, times=times, chunk=50)
    assert_bits_equal(remote.outputs["stm"], local.outputs["stm"], "outputs stm")
    assert list(remote.outputs["t"]) == times
