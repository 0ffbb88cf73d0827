#!/usr/bin/env bash
# The GPU batch on the device, in two calls on one warm machine (the second within 30 s of the
# first; /tmp survives between them):
#   PHASE=1  build the GPU targets (-j16), compile the batch modules of every model (group and
#            thread kernels, both methods) and the two_body per-step modules in parallel, run the
#            GPU tests (test_cuda_batch, the per-step test_cuda subset), and time one-call
#            `sens propagate --backend cuda` against its reported seconds;
#   PHASE=2  the batch throughput table (group and thread kernels against the CPU batch on every
#            core, 10^3 .. 10^5 rows, orders 1 and 2; 10^6 with BIG=1), an Nsight Compute
#            profile of one full launch of each kernel at order 1 and 2, and the per-step
#            backend's Tables 4-5 (sens_table45).
#   carry [".device"]; command: PHASE=1 bash bench/device/batch.sh   (then PHASE=2)
# Logs under $OUT; a short table last.
set -uo pipefail
OUT=${OUT:-/tmp/sens-out}; mkdir -p "$OUT"
root=$(cd "$(dirname "$0")/../.." && pwd)
phase=${PHASE:-1}
export SENS_CACHE_DIR=/tmp/sens-cache NCCL_NVLS_ENABLE=0
if [ "$phase" = 1 ]; then
  bash "$root/.device/unpack.sh" > "$OUT/unpack.log" 2>&1
fi
export CMAKE_PREFIX_PATH=/tmp/deps/usr LD_LIBRARY_PATH=/tmp/deps/usr/lib/x86_64-linux-gnu
{ nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv,noheader; lscpu | grep -E 'Model name|^CPU\(s\)'; } | tee "$OUT/machine.txt"
cd /tmp || exit 1
if [ "$phase" = 1 ]; then
  cmake -S "$root" -B /tmp/b -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 -DSENS_WITH_PYTHON=OFF \
    > "$OUT/cfg.log" 2>&1 || { tail -20 "$OUT/cfg.log"; exit 1; }
  ninja -C /tmp/b -j16 test_cuda test_cuda_batch sens_batch_bench sens_table45 sens_cli sens_tools \
    > "$OUT/build.log" 2>&1 || { grep -a -E 'error|FAILED' -A3 "$OUT/build.log" | head -40; exit 1; }
  echo "built after ${SECONDS} s"
  arch=$(nvidia-smi --query-gpu=compute_cap --format=csv,noheader | head -n 1 | tr -d '.')
  pids=""
  for mo in two_body:1 two_body:2 two_body:1:verner98 two_body:2:verner98; do
    SENS_CUDA_PRECOMPILE=$arch SENS_CUDA_PRECOMPILE_ONLY=$mo /tmp/b/bin/test_cuda \
      --gtest_filter=CudaNvrtc.PopulateCacheWhenAsked >> "$OUT/nvrtc.log" 2>&1 & pids="$pids $!"
  done
  for m in two_body two_body_j2 cr3bp orbit_raising shuttle_reentry; do
    for mo in $m:1 $m:2 $m:1:verner98 $m:2:verner98; do
      SENS_CUDA_PRECOMPILE=$arch SENS_CUDA_PRECOMPILE_ONLY=$mo /tmp/b/bin/test_cuda_batch \
        --gtest_filter=CudaBatchNvrtc.PopulateCacheWhenAsked >> "$OUT/nvrtc.log" 2>&1 & pids="$pids $!"
    done
  done
  # The thread kernel's modules for two_body (its test and the throughput table's comparison).
  for mo in two_body:1 two_body:2; do
    SENS_CUDA_PRECOMPILE=$arch SENS_CUDA_PRECOMPILE_ONLY=$mo SENS_CUDA_PRECOMPILE_THREAD=1 /tmp/b/bin/test_cuda_batch \
      --gtest_filter=CudaBatchNvrtc.PopulateCacheWhenAsked >> "$OUT/nvrtc.log" 2>&1 & pids="$pids $!"
  done
  for p in $pids; do wait $p; done
  echo "modules compiled after ${SECONDS} s: $(ls $SENS_CACHE_DIR/cuda | wc -l) in the cache"
  cd /tmp/b || exit 1
  timeout ${BATCH_TEST_TIMEOUT:-200} ./bin/test_cuda_batch --gtest_filter='CudaBatch.*:-CudaBatch.ThroughputWhenAsked' \
    > "$OUT/batch_tests.log" 2>&1; echo "batch tests rc=$?"
  grep -a -E '^\[ +(OK|FAILED|PASSED|SKIPPED) +\]|gpu batch\]|Failure|Which is' "$OUT/batch_tests.log" | head -60
  grep -a -m 4 "\[ diag \]" "$OUT/batch_tests.log" | cut -c1-400
  timeout ${CUDA_TEST_TIMEOUT:-120} ./bin/test_cuda --gtest_filter='Cuda.HundredRevolutions*:Cuda.PerStepMaps*:Cuda.AgreesWith*' \
    > "$OUT/cuda_tests.log" 2>&1; echo "per-step tests rc=$?"
  grep -a -E '^\[ +(OK|FAILED|PASSED) +\]|100 revs|Failure' "$OUT/cuda_tests.log" | head -20
  el="a=8300,e=0.49,i=35,raan=20,argp=9,nu=0"
  for args in "--model cr3bp --state 0.8234,0,0,0,0.1263,0 --tof 2.7 --order 1" \
              "--model two_body --elements $el --tof 1468800 --order 2"; do
    for b in variational cuda cuda; do
      s=$(date +%s.%N)
      # shellcheck disable=SC2086
      sec=$(./bin/sens propagate --backend $b $args --json - | python3 -c 'import json,sys; print(json.load(sys.stdin)["seconds"])')
      e=$(date +%s.%N)
      echo "$b $args: seconds $sec, process wall $(python3 -c "print(round($e-$s, 4))")"
    done
  done 2>&1 | tee "$OUT/cli_seconds.txt"
  echo "phase 1 done after ${SECONDS} s"
  exit 0
fi
cd /tmp/b || exit 1
big=${BIG:-0}
sizes=1000,10000,100000
[ "$big" = 1 ] && sizes=1000,10000,100000,1000000
timeout ${BATCH_BENCH_TIMEOUT:-300} ./bin/sens_batch_bench --sizes=$sizes --orders=1,2 --threads=$(nproc) --repeat=${REPEAT:-3} \
  --gpu-kernels=group,thread --csv="$OUT/batch.csv" 2>&1 | tee "$OUT/batch_bench.log"
echo "throughput done after ${SECONDS} s"
ncu_bin=$(command -v ncu || ls /opt/nvidia/nsight-compute/*/ncu /usr/local/cuda/bin/ncu 2>/dev/null | head -n 1)
for order in 1 2; do
  for kernel in ${NCU_KERNELS:-group thread}; do
    # The warm-up call launches first (64 rows); the timed batch of 10^4 rows is the second launch.
    timeout ${NCU_TIMEOUT:-90} "$ncu_bin" --clock-control none --target-processes all -k regex:sens_batch \
      --launch-skip 1 -c 1 --section SpeedOfLight --section MemoryWorkloadAnalysis --section Occupancy \
      --section LaunchStats --section WarpStateStats --section SchedulerStats --section ComputeWorkloadAnalysis \
      --print-units base ./bin/sens_batch_bench --sizes=10000 --orders=$order --threads=$(nproc) --repeat=1 \
      --gpu-kernels=$kernel --csv=/tmp/ncu_$order.csv > "$OUT/ncu_${kernel}_order$order.txt" 2>&1
    echo "ncu $kernel order $order rc=$?"
    grep -a -E "Grid Size|Block Size|Duration|Registers Per|Achieved Occupancy|Theoretical Occupancy|L1/TEX Hit|Compute \(SM\) Throughput|Issued Warp Per|No Eligible|Dynamic Shared" "$OUT/ncu_${kernel}_order$order.txt" | head -14
  done
done
echo "profiles done after ${SECONDS} s"
if [ "${TABLE45:-1}" = 1 ]; then
  timeout ${TABLE_TIMEOUT:-200} ./bin/sens_table45 --csv "$OUT/table45.csv" 2>&1 | tail -n 30 > "$OUT/table45.log"
  cat "$OUT/table45.log" | head -n 14
fi
echo "phase 2 done after ${SECONDS} s"
grep -a "^| " "$OUT/batch_bench.log"
