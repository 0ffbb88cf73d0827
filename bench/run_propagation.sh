#!/usr/bin/env bash
# sens: the propagation benchmark, tables as CSV + markdown under bench/results/.
#
#   bench/run_propagation.sh BUILD_DIR [extra Google Benchmark / --sens_* flags]
#
# Builds sens_propagation_bench in BUILD_DIR (configure it Release; ninja or make, 2 jobs), runs it
# pinned to one core with taskset when available (SENS_BENCH_CPU, default: the last CPU this
# process may use), with REPS repetitions (default 5) and reports per benchmark the median CPU time
# per propagation. Writes
#   bench/results/propagation_<host>.csv   one line per benchmark (long format)
#   bench/results/propagation_<host>.md    the tables (ratios to state only, odeint beside them)
#   bench/results/propagation_<host>.json  Google Benchmark's raw output
# Environment: REPS, MIN_TIME (seconds per repetition, default 0.5), SENS_BENCH_CPU, OUT_DIR,
# NOTE (a line for the markdown, e.g. "machine was loaded").
# A quick look: REPS=1 MIN_TIME=0 bench/run_propagation.sh build --sens_rows=4.25,17
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ $# -lt 1 ]]; then
  echo "usage: $0 BUILD_DIR [flags for sens_propagation_bench]" >&2
  exit 2
fi
build="$1"; shift
reps="${REPS:-5}"
min_time="${MIN_TIME:-0.5}"
out="${OUT_DIR:-${here}/results}"
host="$(hostname -s 2>/dev/null || hostname)"
rev="$(git -C "${here}/.." rev-parse --short HEAD 2>/dev/null || echo unknown)"
if [[ -n "$(git -C "${here}/.." status --porcelain --untracked-files=no -- . ':!bench/results' 2>/dev/null)" ]]; then
  rev="${rev} plus uncommitted changes"
fi

cmake --build "${build}" --target sens_propagation_bench -j 2
exe="$(find "${build}" -type f -name sens_propagation_bench -perm -u+x | head -n 1)"
[[ -n "${exe}" ]] || { echo "$0: sens_propagation_bench not found under ${build} (is libbenchmark-dev installed?)" >&2; exit 1; }

pin=()
if command -v taskset >/dev/null; then
  cpu="${SENS_BENCH_CPU:-$(taskset -cp $$ | sed 's/.*: //' | tr ',' '\n' | tail -n 1 | sed 's/.*-//')}"
  pin=(taskset -c "${cpu}")
  echo "pinned to CPU ${cpu}"
fi
mkdir -p "${out}"
"${pin[@]}" "${exe}" \
  --benchmark_repetitions="${reps}" \
  --benchmark_min_time="${min_time}" \
  --benchmark_out="${out}/propagation_${host}.json" --benchmark_out_format=json \
  --sens_csv="${out}/propagation_${host}.csv" \
  --sens_md="${out}/propagation_${host}.md" \
  --sens_revision="commit ${rev}, $(uname -m), $(nproc) CPUs, ${CXX_ID:-$(c++ --version 2>/dev/null | head -n 1)}" \
  ${NOTE:+"--sens_note=${NOTE}"} \
  "$@"
echo "wrote ${out}/propagation_${host}.{csv,md,json}"
