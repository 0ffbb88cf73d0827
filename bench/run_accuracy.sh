#!/usr/bin/env bash
# sens: the derivative-accuracy study, CSV + PNG under bench/results/accuracy/.
#
#   bench/run_accuracy.sh BUILD_DIR [OUT_DIR] [-- extra sens_accuracy_study flags]
#
# BUILD_DIR is a configured sens build tree; the script builds sens_accuracy_study there (ninja or
# make, 2 jobs), runs it (about a minute: the STT part runs ~10^4 propagations) and plots with
# gnuplot (Debian gnuplot-nox). OUT_DIR defaults to bench/results/accuracy in the source tree.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ $# -lt 1 ]]; then
  echo "usage: $0 BUILD_DIR [OUT_DIR] [-- flags for sens_accuracy_study]" >&2
  exit 2
fi
build="$1"; shift
out="${here}/results/accuracy"
if [[ $# -gt 0 && "$1" != "--" ]]; then out="$1"; shift; fi
[[ $# -gt 0 && "$1" == "--" ]] && shift

cmake --build "${build}" --target sens_accuracy_study -j 2
exe="$(find "${build}" -type f -name sens_accuracy_study -perm -u+x | head -n 1)"
[[ -n "${exe}" ]] || { echo "$0: sens_accuracy_study not found under ${build}" >&2; exit 1; }
command -v gnuplot >/dev/null || { echo "$0: gnuplot not found (Debian: apt-get install gnuplot-nox)" >&2; exit 1; }

mkdir -p "${out}"
"${exe}" "${out}" "$@"
gnuplot -e "dir='${out}'" "${here}/plot_accuracy.gp"
echo "wrote ${out}/{scalar_first,scalar_second,stm,stt}.{csv,png} and ${out}/summary.md"
