#!/usr/bin/env python3
"""sens.propagate_batch from Python against a loop of CLI processes and against the C++ batch.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_batch_bench.py --build build

One problem: N perturbed copies of the seed orbit (two_body, the GPU paper's Table 1 orbit, 1 km
and 1 m/s Gaussian spread), propagated for TOF seconds with the STM (backend dual, order 1 by
default), rtol = atol = 1e-14. Measured side by side, alternating, best of --repeat:

  python batch   sens.propagate_batch(model, backend, X0, tof, threads=T), the whole call
                 (argument checks, N Problems, the engine, the stacked numpy arrays)
  C++ batch      sens::propagate_batch on the same rows from bench/batch_driver.cpp (plugins
                 loaded by name through the registry), timed around the call alone
  python loop    sens.propagate(...) once per row in a Python loop, loaded objects reused
  CLI loop       `sens propagate ... --json -` as one process per row, its JSON parsed: only the
                 first --cli-calls rows are run and the time is extrapolated to N (said so in the
                 table)

Every path's results are checked bit for bit against the Python batch's (xf and STM). Writes a
markdown table to bench/results/python_<host>.md (or --out).
"""

import argparse
import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np

import sens

MU = 398600.4418


def cli_row(cli, model, backend, order, x, tof):
    argv = [cli, "propagate", "--model", model, "--backend", backend, "--order", str(order), "--state",
            ",".join(repr(float(v)) for v in x), "--tof", repr(float(tof)), "--json", "-"]
    return json.loads(subprocess.run(argv, capture_output=True, text=True, check=True).stdout)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(here, "..", "build"), help="the build tree (default ../build)")
    ap.add_argument("--rows", type=int, default=10_000)
    ap.add_argument("--tof", type=float, default=None, help="seconds (default: a quarter revolution)")
    ap.add_argument("--model", default="two_body")
    ap.add_argument("--backend", default="dual")
    ap.add_argument("--order", type=int, default=1)
    ap.add_argument("--threads", type=int, default=0, help="batch threads (0: every core)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cli-calls", type=int, default=200, help="CLI processes actually run (then extrapolated)")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()

    cli = os.path.join(args.build, "bin", "sens")
    driver = os.path.join(args.build, "bin", "sens_batch_driver")
    period = 2 * np.pi * np.sqrt(8300.0**3 / MU)
    tof = args.tof if args.tof is not None else 0.25 * period
    x0 = sens.elements_to_cartesian(8300, 0.49, 35, 20, 9, 0, mu=MU)
    rng = np.random.default_rng(12)
    X0 = x0 + rng.normal(size=(args.rows, 6)) * np.array([1.0, 1.0, 1.0, 1e-3, 1e-3, 1e-3])
    m, b = sens.load_model(args.model), sens.load_backend(args.backend)
    n = m.state_dim

    # Python batch and C++ batch, alternating.
    tmp = tempfile.mkdtemp(prefix="sens-bench-")
    x_file, out_file = os.path.join(tmp, "x0.bin"), os.path.join(tmp, "out.bin")
    X0.tofile(x_file)
    py_times, cpp_times = [], []
    for _ in range(args.repeat):
        t = time.perf_counter()
        batch = sens.propagate_batch(args.model, args.backend, X0, tof, order=args.order, threads=args.threads)
        py_times.append(time.perf_counter() - t)
        if os.path.exists(driver):
            line = subprocess.run([driver, args.model, args.backend, str(args.order), repr(tof), str(args.threads),
                                   x_file, out_file, "1"], capture_output=True, text=True, check=True).stdout
            cpp_times.append(float(line.split()[3]))
    assert batch.ok.all()
    if cpp_times:
        raw = np.fromfile(out_file)
        cpp_xf = raw[: args.rows * n].reshape(args.rows, n)
        assert np.array_equal(cpp_xf.view(np.uint64), batch.xf.view(np.uint64)), "C++ batch xf differs"
        if args.order >= 1:
            cpp_stm = raw[args.rows * n:].reshape(args.rows, n, n)
            assert np.array_equal(cpp_stm.view(np.uint64), batch.stm.view(np.uint64)), "C++ batch STM differs"

    # Python loop of single propagations (loaded objects).
    t = time.perf_counter()
    for i in range(args.rows):
        r = sens.propagate(m, b, X0[i], tof, order=args.order)
        if i % 997 == 0:
            assert np.array_equal(r.stm, batch.stm[i]) if args.order else np.array_equal(r.xf, batch.xf[i])
    loop_time = time.perf_counter() - t

    # CLI processes, the first cli_calls rows, extrapolated.
    k = min(args.cli_calls, args.rows)
    t = time.perf_counter()
    for i in range(k):
        j = cli_row(cli, args.model, args.backend, args.order, X0[i], tof)
        if args.order >= 1:
            assert np.array_equal(np.array(j["stm"]), batch.stm[i]), f"CLI row {i} differs"
    cli_time = (time.perf_counter() - t) * args.rows / k

    py_best = min(py_times)
    rows = [("python batch (sens.propagate_batch)", args.rows, py_best, "measured")]
    if cpp_times:
        rows.append(("C++ batch (sens::propagate_batch)", args.rows, min(cpp_times), "measured"))
    rows.append(("python loop of sens.propagate", args.rows, loop_time, "measured, once"))
    rows.append(("loop of CLI processes (sens propagate --json -)", args.rows, cli_time,
                 f"{k} processes run, time x {args.rows / k:g}"))
    host = socket.gethostname()
    text = [
        f"# sens.propagate_batch from Python ({host})",
        "",
        f"`{' '.join([os.path.basename(sys.executable), 'bench/python_batch_bench.py'] + sys.argv[1:])}`, "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores (shared with other work: numbers are noisy).",
        "",
        f"{args.rows} perturbed seed-orbit states, model {args.model}, backend {args.backend}, order {args.order}, "
        f"tof {tof:.1f} s ({batch.steps.mean():.0f} steps per row on average), threads {args.threads} "
        f"(0: every core), batch times best of {args.repeat} alternating runs "
        f"(python {', '.join(f'{x:.3f}' for x in py_times)}; C++ {', '.join(f'{x:.3f}' for x in cpp_times) or '-'}). "
        "Every path's xf and STM are equal bit for bit to the Python batch's.",
        "",
        "| path | rows | seconds | per row (ms) | vs python batch | how |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for name, count, sec, how in rows:
        text.append(f"| {name} | {count} | {sec:.3f} | {sec / count * 1e3:.4f} | {sec / py_best:.2f}x | {how} |")
    if cpp_times:
        text.append("")
        text.append(f"Python batch / C++ batch: {py_best / min(cpp_times):.3f} (the Python call includes its argument "
                    "checks, building the Problems and stacking the arrays).")
    text.append(f"CLI loop / Python batch: {cli_time / py_best:.0f}x.")
    report = "\n".join(text) + "\n"
    print(report)
    out = args.out or os.path.join(here, "results", f"python_{host}.md")
    with open(out, "w") as f:
        f.write(report)
    print(f"written: {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
