#!/usr/bin/env bash
# sens: the work-precision benchmark, CSV + PNG under bench/results/.
#
#   bench/run_work_precision.sh BUILD_DIR [REPS=3]
#
# Builds sens_work_precision in BUILD_DIR (use a Release build for timings), runs it on the seed
# orbit over 17 days, pinned to one core, and plots with gnuplot.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[[ $# -ge 1 ]] || { echo "usage: $0 BUILD_DIR [REPS]" >&2; exit 2; }
build="$1"
reps="${2:-3}"
cmake --build "${build}" --target sens_work_precision -j 2
exe="$(find "${build}" -type f -name sens_work_precision -perm -u+x | head -n 1)"
out="${here}/results"
# Pinned to one core like bench/run_propagation.sh (SENS_BENCH_CPU, default: the last CPU this
# process may use), so that the time ratios are of one core.
pin=()
if command -v taskset >/dev/null; then
  cpu="${SENS_BENCH_CPU:-$(taskset -cp $$ | sed 's/.*: //' | tr ',' '\n' | tail -n 1 | sed 's/.*-//')}"
  pin=(taskset -c "${cpu}")
  echo "pinned to CPU ${cpu}"
fi
"${pin[@]}" "${exe}" --days=17 --reps="${reps}" --csv="${out}/work_precision.csv" | tee "${out}/work_precision.txt"
gnuplot -e "csv='${out}/work_precision.csv'; png='${out}/work_precision.png'" "${here}/plot_work_precision.gp"
echo "wrote ${out}/work_precision.{csv,txt,png}"
