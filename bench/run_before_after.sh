#!/usr/bin/env bash
# sens: the n = 6 propagation speed of two builds side by side (to check that a change does not
# slow it down), interleaved in one run on one pinned core so that the machine's drift hits both alike.
#
#   bench/run_before_after.sh BEFORE_BIN AFTER_BIN [ROUNDS]
#
# BEFORE_BIN, AFTER_BIN: sens_propagation_bench executables (for instance one built from an older
# commit in a git worktree). Each round runs BEFORE, AFTER, and AFTER with --sens_plain_update
# (the uncompensated update, IntegratorOptions::compensated = false) on the 17-day row, REPS
# repetitions each (default 3), and the markdown table printed at the end has per benchmark the
# median over the rounds of the per-round medians of CPU time, and the ratio AFTER / BEFORE.
# Environment: REPS, FILTER (Google Benchmark regex), SENS_BENCH_CPU (default: the last CPU).
set -euo pipefail
[[ $# -ge 2 ]] || { echo "usage: $0 BEFORE_BIN AFTER_BIN [ROUNDS]" >&2; exit 2; }
before="$1" after="$2" rounds="${3:-3}"
reps="${REPS:-3}"
filter="${FILTER:-sens.variational|sens.dual|sens.hyperdual/stt/}"
cpu="${SENS_BENCH_CPU:-$(taskset -cp $$ | sed 's/.*: //' | tr ',' '\n' | tail -n 1 | sed 's/.*-//')}"
tmp="$(mktemp -d)"
trap 'rm -rf "${tmp}"' EXIT
for ((r = 0; r < rounds; ++r)); do
  i=0
  for run in "before|${before}|" "after|${after}|" "after-plain|${after}|--sens_plain_update"; do
    IFS='|' read -r label exe extra <<<"${run}"
    taskset -c "${cpu}" "${exe}" ${extra} --sens_rows=17 --benchmark_filter="${filter}" \
      --benchmark_repetitions="${reps}" --benchmark_min_time=0.3 --benchmark_report_aggregates_only=true \
      --benchmark_out="${tmp}/${r}_${i}_${label}.json" --benchmark_out_format=json >/dev/null 2>&1
    i=$((i + 1))
  done
done
python3 - "${tmp}" "${before}" "${after}" "${cpu}" <<'PY'
import glob, json, os, statistics, sys
tmp, before, after, cpu = sys.argv[1:5]
t = {}
for path in sorted(glob.glob(os.path.join(tmp, "*.json"))):
    label = os.path.basename(path).split("_", 2)[2][:-5]
    for b in json.load(open(path))["benchmarks"]:
        if b.get("aggregate_name") == "median":
            name = "/".join(b["run_name"].split("/")[:2])
            t.setdefault(name, {}).setdefault(label, []).append(b["cpu_time"])
print(f"before: `{before}`  \nafter: `{after}`  \npinned to CPU {cpu}; CPU ms per propagation, 17 days; "
      "median over rounds of the per-round medians (min in brackets)\n")
print("| benchmark | before | after | after, plain update | after / before | plain / before |")
print("|---|---:|---:|---:|---:|---:|")
for name, v in t.items():
    m = {k: statistics.median(x) for k, x in v.items()}
    lo = {k: min(x) for k, x in v.items()}
    cell = lambda k: f"{m[k]:.1f} ({lo[k]:.1f})" if k in m else "-"
    ratio = lambda k: f"{m[k] / m['before']:.3f}" if k in m and "before" in m else "-"
    print(f"| {name} | {cell('before')} | {cell('after')} | {cell('after-plain')} | {ratio('after')} | {ratio('after-plain')} |")
PY
