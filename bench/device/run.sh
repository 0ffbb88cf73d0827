#!/usr/bin/env bash
# Runs ON the device machine (see bench/device/NOTES.md): unpacks the carried dependencies,
# builds for sm_90, runs the GPU tests (test_cuda, test_cuda_batch), `sens validate` of cuda
# against dual / hyperdual after 100 revolutions of the seed orbit, the Table 4/5 benchmark and
# the batch throughput benchmark (GPU batch vs the CPU batch on all cores, $OUT/batch.csv);
# prints a short table last.
# Logs and CSVs go to $OUT (at most 8 files come back; the SENS_NATIVE tree's, the plots and the
# build logs in $OUT/native.tar.gz).
#   carry [".device"]; command: bash bench/device/run.sh
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${OUT:-/tmp/sens-out}
mkdir -p "$OUT"
log=$OUT/build_and_tests.log
exec 3>&1
say() { echo "== $*" | tee -a "$log" >&3; }
t0=$(date +%s)
if [ -d "$root/.device" ]; then
  bash "$root/.device/unpack.sh" >>"$log" 2>&1
  export CMAKE_PREFIX_PATH=/tmp/deps/usr LD_LIBRARY_PATH=/tmp/deps/usr/lib/x86_64-linux-gnu${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
fi
export NCCL_NVLS_ENABLE=0
{ nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv; lscpu | grep -E 'Model name|^CPU\(s\)'; date -u; } > "$OUT/machine.txt" 2>&1
cat "$OUT/machine.txt"
say "sources"
# A scratch copy of the checkout (without build trees and the carried dependencies). Without
# IPOPT (none here unless carried) CMake leaves ocp/ out by itself.
rm -rf /tmp/src && mkdir -p /tmp/src
(cd "$root" && tar cf - --exclude='./build*' --exclude='./.device' --exclude='./.git' --exclude='./out' .) | (cd /tmp/src && tar xf -)
say "configure"
cmake -S /tmp/src -B /tmp/b -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 >>"$log" 2>&1 || { tail -n 40 "$log"; exit 1; }
# A second tree with SENS_NATIVE (-march=native) for the CPU side (`parallel`, the state
# integration), unless NATIVE=0: the same tests and benchmark run in both.
native=${NATIVE:-1}
nlog=$OUT/native/build.log
mkdir -p "$OUT/native"
if [ "$native" = 1 ]; then
  cmake -S /tmp/src -B /tmp/bn -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 -DSENS_NATIVE=ON >>"$nlog" 2>&1 || native=0
fi
say "build"
targets="test_parallel test_cuda test_cuda_batch sens_table45 sens_stepwise_bench sens_cli sens_backend_cuda sens_backend_parallel sens_backend_dual sens_backend_hyperdual sens_backend_variational"
# (The list is read whole first: `ninja ... | grep -q` fails under pipefail when grep exits early,
# which left two_body_j2 out of run 5.)
all_targets=$(ninja -C /tmp/b -t targets all 2>/dev/null)
for m in two_body two_body_j2 cr3bp; do grep -q "^sens_model_$m:" <<<"$all_targets" && targets="$targets sens_model_$m"; done
# The batch throughput benchmark (bench/batch_bench.cpp), where the tree has it.
have_batch_bench=0
grep -q "^sens_batch_bench:" <<<"$all_targets" && { targets="$targets sens_batch_bench"; have_batch_bench=1; }
ninja -C /tmp/b -j16 -k 0 $targets >>"$log" 2>&1 || { echo "BUILD FAILED (going on with what was built):"; grep -a -E "error|FAILED" -A3 "$log" | head -60; }
say "built in $(( $(date +%s) - t0 )) s"
if [ "$native" = 1 ]; then
  ninja -C /tmp/bn -j16 -k 0 test_parallel test_cuda sens_table45 sens_stepwise_bench sens_backend_parallel sens_backend_cuda sens_backend_variational >>"$nlog" 2>&1 ||
    { echo "NATIVE BUILD FAILED:"; grep -a -E "error|FAILED" -A3 "$nlog" | head -30; native=0; }
  say "native tree built after $(( $(date +%s) - t0 )) s"
fi
export SENS_CACHE_DIR=/tmp/sens-cache
say "NVRTC: compiling every model's kernels in parallel into the module cache"
arch=$(nvidia-smi --query-gpu=compute_cap --format=csv,noheader | head -n 1 | tr -d '.')
pids=""
mods="two_body:1 two_body:2 two_body_j2:1 two_body_j2:2 cr3bp:1 cr3bp:2 orbit_raising:1 orbit_raising:2 shuttle_reentry:1 shuttle_reentry:2"
# Verner 9(8)'s modules too (<model>:<order>:verner98; the Cuda.Verner98* and CudaBatch.Verner98* tests).
[ "${BENCH_ONLY:-0}" = 1 ] && mods="two_body:1 two_body:2" || mods="$mods $(for m in $mods; do printf '%s:verner98 ' "$m"; done)"
for mo in $mods; do
  SENS_CUDA_PRECOMPILE=$arch SENS_CUDA_PRECOMPILE_ONLY=$mo /tmp/b/bin/test_cuda --gtest_filter=CudaNvrtc.PopulateCacheWhenAsked >>"$log" 2>&1 &
  pids="$pids $!"
  # The GPU batch kernel of the same model and order (kernels/batch.cuh), a module of its own.
  SENS_CUDA_PRECOMPILE=$arch SENS_CUDA_PRECOMPILE_ONLY=$mo /tmp/b/bin/test_cuda_batch --gtest_filter=CudaBatchNvrtc.PopulateCacheWhenAsked >>"$log" 2>&1 &
  pids="$pids $!"
done
for p in $pids; do wait $p; done
say "compiled after $(( $(date +%s) - t0 )) s; cache: $(ls $SENS_CACHE_DIR/cuda | wc -l) modules"
if [ "${BENCH_ONLY:-0}" != 1 ]; then  # BENCH_ONLY=1: the benchmark alone (little device time left)
say "tests"
(cd /tmp/b && timeout ${TEST_TIMEOUT:-150} ./bin/test_cuda --gtest_filter=-CudaNvrtc.CompilesTheKernelsOfEveryModel*; r1=$?; ./bin/test_parallel; exit $(( r1 | $? ))) > "$OUT/tests.log" 2>&1; trc=$?
grep -E "^\[ +(OK|FAILED|SKIPPED|PASSED) +\]|\[ (100 revs|cpu/gpu|diag) \]|Failure|Expected|Which is" "$OUT/tests.log" | head -80
say "tests rc=$trc after $(( $(date +%s) - t0 )) s"
say "GPU batch tests (test_cuda_batch, appended to tests.log)"
(cd /tmp/b && timeout ${BATCH_TEST_TIMEOUT:-300} ./bin/test_cuda_batch --gtest_filter='-CudaBatchNvrtc.CompilesTheBatchKernel*') > "$OUT/batch_tests.tmp" 2>&1; btrc=$?
grep -E "^\[ +(OK|FAILED|SKIPPED|PASSED) +\]|\[ (gpu batch|diag|row [0-9]+) \]|Failure|Expected|Which is" "$OUT/batch_tests.tmp" | head -80
{ echo; echo "===== test_cuda_batch (rc=$btrc) ====="; cat "$OUT/batch_tests.tmp"; } >> "$OUT/tests.log"; rm -f "$OUT/batch_tests.tmp"
say "batch tests rc=$btrc after $(( $(date +%s) - t0 )) s"
if [ "$native" = 1 ]; then
  # The native tree: all of test_parallel, and the GPU test that compares cuda with parallel bit for bit.
  (cd /tmp/bn && ./bin/test_parallel; r1=$?; timeout 120 ./bin/test_cuda --gtest_filter='Cuda.HundredRevolutions*:Cuda.PerStepMaps*'; exit $(( r1 | $? ))) > "$OUT/native/tests.log" 2>&1; ntrc=$?
  grep -E "^\[ +(FAILED|PASSED) +\]|Failure" "$OUT/native/tests.log" | head -20
  say "native tests rc=$ntrc"
fi
say "per-step work (sens_stepwise_bench, one thread)"
/tmp/b/bin/sens_stepwise_bench 2>&1 | tee "$OUT/native/stepwise_default.log"
[ "$native" = 1 ] && /tmp/bn/bin/sens_stepwise_bench 2>&1 | tee "$OUT/native/stepwise_native.log"
say "validate (CLI, 100 revolutions of the seed orbit)"
tof=$(python3 -c 'import math; print(100*2*math.pi*math.sqrt(8300.0**3/398600.4418))')
el="a=8300,e=0.49,i=35,raan=20,argp=9,nu=0"
cli=/tmp/b/bin/sens
{
  $cli list
  $cli validate --model two_body --elements $el --tof "$tof" --backends dual,cuda,parallel
  $cli validate --model two_body --elements $el --tof "$tof" --order 2 --backends hyperdual,cuda,parallel
  $cli validate --model two_body_j2 --elements $el --tof "$tof" --backends dual,cuda
  $cli validate --model two_body_j2 --elements $el --tof "$tof" --order 2 --backends hyperdual,cuda
  $cli validate --model cr3bp --state 0.8234,0,0,0,0.1263,0 --tof 2.7 --order 2 --backends hyperdual,cuda
} > "$OUT/validate.log" 2>&1
cat "$OUT/validate.log" | grep -v "^  " | head -60
fi
say "benchmark after $(( $(date +%s) - t0 )) s"
timeout ${BENCH_TIMEOUT:-240} /tmp/b/bin/sens_table45 --csv "$OUT/table45.csv" ${SENS_BENCH_ARGS:-} 2>&1 | tee "$OUT/bench.log"
if [ "$native" = 1 ]; then
  say "benchmark, native tree, after $(( $(date +%s) - t0 )) s"
  timeout ${BENCH_TIMEOUT:-240} /tmp/bn/bin/sens_table45 --csv "$OUT/native/table45.csv" ${SENS_BENCH_ARGS:-} > "$OUT/native/bench.log" 2>&1
fi
# The batch throughput (issue 12): 10^3..10^6 trajectories of one revolution of the seed orbit at
# rtol = atol = 1e-14, orders 1 and 2, the GPU batch (cuda through propagate_batch) against the
# CPU batch on all cores ($(nproc) threads), CSV in $OUT/batch.csv, the log in the archive. The
# arguments are bench/batch_bench.cpp's (BATCH_BENCH_ARGS replaces them); where that benchmark is
# not in the tree, test_cuda_batch's CudaBatch.ThroughputWhenAsked measures the same table with
# the CPU side up to 10^5 rows.
say "batch throughput after $(( $(date +%s) - t0 )) s"
batch_log=$OUT/native/batch_bench.log
brc=0
if [ "$have_batch_bench" = 1 ] && [ -x /tmp/b/bin/sens_batch_bench ]; then
    timeout ${BATCH_BENCH_TIMEOUT:-420} /tmp/b/bin/sens_batch_bench \
    ${BATCH_BENCH_ARGS:---sizes=1000,10000,100000 --orders=1,2 --threads=$(nproc) --revolutions=1 --repeat=1 --csv=$OUT/batch.csv} \
    2>&1 | tee -a "$batch_log"
  brc=${PIPESTATUS[0]}
fi
if [ ! -s "$OUT/batch.csv" ] && [ "$brc" != 124 ]; then  # (not again after a timeout)
  echo "no batch.csv from sens_batch_bench (absent, or other arguments): CudaBatch.ThroughputWhenAsked instead" | tee -a "$batch_log"
  SENS_BATCH_THROUGHPUT_CSV=$OUT/batch.csv SENS_BATCH_THROUGHPUT_THREADS=$(nproc) timeout ${BATCH_BENCH_TIMEOUT:-420} \
    /tmp/b/bin/test_cuda_batch --gtest_filter=CudaBatch.ThroughputWhenAsked 2>&1 | tee -a "$batch_log"
  brc=${PIPESTATUS[0]}
fi
say "batch throughput rc=$brc (124: the timeout) after $(( $(date +%s) - t0 )) s"
[ -f "$OUT/batch.csv" ] && cat "$OUT/batch.csv"
python3 "$root/bench/device/plot.py" "$OUT/table45.csv" "$OUT/native" >>"$log" 2>&1 || echo "(plots failed, see log)"
# At most 8 files come back: the native tree's results, the plots and its logs go in one archive.
(cd "$OUT" && tar czf native.tar.gz native && rm -rf native)
say "done after $(( $(date +%s) - t0 )) s"
cat "$OUT/bench.log" | head -n 8
echo "native tree:"
tar xzf "$OUT/native.tar.gz" -O native/bench.log 2>/dev/null | head -n 8 | cut -c1-140
tar xzf "$OUT/native.tar.gz" -O native/bench.log 2>/dev/null | grep "threads=" 
