#!/usr/bin/env bash
# The paper's node-refinement procedure with the exact Hessian (docs/ocp.md, "Warm start" and
# "Results"): each problem solved cold at 100 nodes, then at 200 and 300 nodes warm-started from
# that 100-node solution, once primal-dual (the default: multipliers interpolated too) and once
# primal only (--warm-start-multipliers off, the earlier behaviour). Writes
# bench/results/ocp/warm_start.md (one line per solve: command, status, iterations, CPU and wall
# seconds, objective, discrepancy). Usage: bench/ocp/run_warm_start.sh BUILD_DIR
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="$(cd "${1:?usage: bench/ocp/run_warm_start.sh BUILD_DIR}" && pwd)"
cmake --build "$build" -j2 --target sens sens_model_orbit_raising sens_model_shuttle_reentry
sens="$build/bin/sens"
out="$root/bench/results/ocp/warm_start.md"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
blas="$(readlink -f /lib/x86_64-linux-gnu/libblas.so.3 2>/dev/null || echo unknown)"
{
  echo "# Warm starts, exact Hessian (bench/ocp/run_warm_start.sh)"
  echo
  echo "$(date -u +%Y-%m-%d), $(nproc) CPUs ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)), libblas.so.3 -> $blas,"
  echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg). CPU s: process CPU time of the IPOPT solve."
  echo
  echo "| problem | nodes | start | iterations | CPU s | wall s | objective | tf | discrepancy mean / max | status |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
} > "$out"
run() {  # label start-label args...
  local label="$1" start="$2"
  shift 2
  "$sens" ocp solve "$@" --json "$tmp/last.json" > "$tmp/log" 2>&1 || true
  python3 - "$tmp/last.json" "$label" "$start" "$*" >> "$out" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
d = j["discrepancy"]
print(f"| {sys.argv[2]} | {j['nodes']} | {sys.argv[3]} | {j['iterations']} | {j['cpu_seconds']:.2f} | "
      f"{j['wall_seconds']:.2f} | {j['objective']:.12g} | {j['tf']:.6g} | {d['mean']:.2g} / {d['max']:.2g} | {j['status']} |")
EOF
}
for spec in "shuttle, q <= 70|--problem shuttle --heating-limit on" "shuttle, no limit|--problem shuttle --heating-limit off" \
            "orbit raising|--problem orbit_raising"; do
  label="${spec%%|*}"
  args="${spec#*|}"
  # shellcheck disable=SC2086
  run "$label" cold $args --nodes 100
  cp "$tmp/last.json" "$tmp/cold100.json"
  for n in 200 300; do
    # shellcheck disable=SC2086
    run "$label" "warm (primal-dual)" $args --nodes "$n" --warm-start "$tmp/cold100.json"
    # shellcheck disable=SC2086
    run "$label" "warm (primal only)" $args --nodes "$n" --warm-start "$tmp/cold100.json" --warm-start-multipliers off
  done
done
echo >> "$out"
echo "Commands: \`sens ocp solve <problem> --nodes 100 --json s100.json\`, then \`sens ocp solve <problem> --nodes N" \
     "--warm-start s100.json [--warm-start-multipliers off]\` (all other options at their defaults)." >> "$out"
cat "$out"
