#!/usr/bin/env python3
"""Markdown Tables 4 and 5 (and the tail / accuracy table) from sens_table45's CSV, so that the
numbers in bench/results/device/README.md are the CSV's. Usage: tables.py table45.csv"""
import csv
import sys

rows = list(csv.DictReader(open(sys.argv[1])))


def f(r, k, fmt="{:.4f}"):
    v = r.get(k, "")
    try:
        x = float(v)
    except ValueError:
        return "-"
    return "-" if x != x else fmt.format(x)


def table(title, cols):
    print(f"## {title}\n")
    print("| " + " | ".join(h for h, _, _ in cols) + " |")
    print("| " + " | ".join("---:" for _ in cols) + " |")
    for r in rows:
        print("| " + " | ".join(f(r, k, fm) for _, k, fm in cols) + " |")
    print()


s, r3, e = "{:.4f}", "{:.3f}", "{:.2e}"
table("Table 4: state + STM [s]", [
    ("TOF [d]", "tof_days", "{:g}"), ("steps", "steps", "{:.0f}"), ("state only", "state_s", s),
    ("variational", "stm_variational_s", s), ("parallel", "stm_parallel_s", s), ("parallel tree", "stm_parallel_tree_s", s),
    ("cuda", "stm_cuda_s", s), ("cuda tree", "stm_cuda_tree_s", s),
    ("cuda / state (paired)", "stm_cuda_over_state", r3), ("cuda / state (minima)", "stm_cuda_over_state_min", r3),
    ("parallel / state (paired)", "stm_parallel_over_state", r3), ("parallel / state (minima)", "stm_parallel_over_state_min", r3),
    ("Eq. 6 (var / cuda)", "eq6_stm_cuda", "{:.2f}"), ("Eq. 7 (var / state)", "eq7_stm", "{:.2f}")])
table("Table 5: state + STM + STT [s]", [
    ("TOF [d]", "tof_days", "{:g}"), ("state only", "state_s", s), ("variational", "stt_variational_s", "{:.3f}"),
    ("parallel", "stt_parallel_s", s), ("parallel tree", "stt_parallel_tree_s", s), ("cuda", "stt_cuda_s", s),
    ("cuda tree", "stt_cuda_tree_s", s), ("cuda / state (paired)", "stt_cuda_over_state", r3),
    ("cuda / state (minima)", "stt_cuda_over_state_min", r3), ("parallel / state (paired)", "stt_parallel_over_state", r3),
    ("parallel / state (minima)", "stt_parallel_over_state_min", r3), ("Eq. 6 (var / cuda)", "eq6_stt_cuda", "{:.2f}"),
    ("Eq. 7 (var / state)", "eq7_stt", "{:.2f}")])
table("Tail and accuracy (cuda, against variational)", [
    ("TOF [d]", "tof_days", "{:g}"), ("STM GPU [ms]", "stm_cuda_gpu_ms", "{:.2f}"), ("STM tail [ms]", "stm_cuda_tail_ms", "{:.3f}"),
    ("STT GPU [ms]", "stt_cuda_gpu_ms", "{:.2f}"), ("STT tail [ms]", "stt_cuda_tail_ms", "{:.3f}"),
    ("STM err", "stm_err_cuda", e), ("STT err", "stt_err_cuda", e), ("STM err tree", "stm_err_cuda_tree", e),
    ("STT err tree", "stt_err_cuda_tree", e), ("STM err parallel", "stm_err_parallel", e), ("STT err parallel", "stt_err_parallel", e)])
