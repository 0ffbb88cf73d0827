#!/usr/bin/env bash
# A device run that profiles the GPU batch kernel and checks it against the CPU, in one call of
# about six minutes: builds the GPU targets, compiles every model's batch modules in parallel,
# profiles one launch of the batch kernel per order with Nsight Compute (10^4 rows of one revolution
# of the seed orbit), times one-call `sens propagate --backend cuda` against its reported
# `seconds`, and runs the GPU batch tests (bit for bit with `dual` / `hyperdual`).
#   carry [".device"]; command: bash bench/device/profile.sh
# Logs and reports under $OUT; the profile as text in $OUT/ncu_order{1,2}.txt.
set -uo pipefail
OUT=${OUT:-/tmp/sens-out}; mkdir -p "$OUT"
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/.device/unpack.sh" > "$OUT/unpack.log" 2>&1
export CMAKE_PREFIX_PATH=/tmp/deps/usr LD_LIBRARY_PATH=/tmp/deps/usr/lib/x86_64-linux-gnu SENS_CACHE_DIR=/tmp/sens-cache
export NCCL_NVLS_ENABLE=0
{ nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv; lscpu | grep -E 'Model name|^CPU\(s\)'; } | tee "$OUT/machine.txt"
cmake -S "$root" -B /tmp/b -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 -DSENS_WITH_PYTHON=OFF \
  -DSENS_BUILD_TESTS=ON > "$OUT/cfg.log" 2>&1 || { tail -20 "$OUT/cfg.log"; exit 1; }
ninja -C /tmp/b -j16 test_cuda_batch sens_batch_bench sens_cli sens_backend_cuda sens_backend_dual \
  sens_backend_hyperdual sens_backend_variational sens_model_two_body sens_model_two_body_j2 sens_model_cr3bp \
  > "$OUT/build.log" 2>&1 || { grep -a -E 'error|FAILED' -A3 "$OUT/build.log" | head -40; exit 1; }
echo "built after ${SECONDS} s"
arch=$(nvidia-smi --query-gpu=compute_cap --format=csv,noheader | head -n 1 | tr -d '.')
pids=""
for mo in ${PROFILE_MODULES:-two_body:1 two_body:2 two_body_j2:1 two_body_j2:2 cr3bp:1 cr3bp:2 orbit_raising:1 orbit_raising:2 shuttle_reentry:1 shuttle_reentry:2}; do
  for m in "$mo" "$mo:verner98"; do
    SENS_CUDA_PRECOMPILE=$arch SENS_CUDA_PRECOMPILE_ONLY=$m /tmp/b/bin/test_cuda_batch \
      --gtest_filter=CudaBatchNvrtc.PopulateCacheWhenAsked >> "$OUT/nvrtc.log" 2>&1 & pids="$pids $!"
  done
done
for p in $pids; do wait $p; done
echo "modules compiled after ${SECONDS} s"
cd /tmp/b
ncu_bin=$(command -v ncu || ls /opt/nvidia/nsight-compute/*/ncu /usr/local/cuda/bin/ncu 2>/dev/null | head -n 1)
for order in 1 2; do
  timeout ${NCU_TIMEOUT:-100} "$ncu_bin" --clock-control none --target-processes all -k sens_batch -c 1 \
    --section SpeedOfLight --section MemoryWorkloadAnalysis --section MemoryWorkloadAnalysis_Tables \
    --section Occupancy --section LaunchStats --section WarpStateStats --section SchedulerStats \
    --section ComputeWorkloadAnalysis --print-units base \
    ./bin/sens_batch_bench --sizes=${NCU_ROWS:-10000} --orders=$order --threads=$(nproc) --repeat=1 \
    > "$OUT/ncu_order$order.txt" 2>&1; echo "ncu order $order rc=$?"
  grep -a -E "Duration|Registers Per|Local|Achieved Occupancy|Theoretical Occupancy|Memory Throughput|DRAM Through|L1/TEX Hit|L2 Hit|Compute \(SM\)|Block Limit|Warp Cycles Per Issued|No Eligible|Issued Warp" "$OUT/ncu_order$order.txt" | head -40
done
echo "profiles done after ${SECONDS} s"
# One-call `seconds` against the process's wall time, the state-only run beside it.
el="a=8300,e=0.49,i=35,raan=20,argp=9,nu=0"
{
  for args in "--model cr3bp --state 0.8234,0,0,0,0.1263,0 --tof 2.7 --order 1" \
              "--model two_body --elements $el --tof 1468800 --order 2"; do
    for b in variational cuda cuda; do
      s=$(date +%s.%N)
      # shellcheck disable=SC2086
      sec=$(./bin/sens propagate --backend $b $args --json - | python3 -c 'import json,sys; print(json.load(sys.stdin)["seconds"])')
      e=$(date +%s.%N)
      echo "$b $args: seconds $sec, process wall $(python3 -c "print($e-$s)")"
    done
  done
} 2>&1 | tee "$OUT/cli_seconds.txt"
timeout ${BATCH_TEST_TIMEOUT:-200} ./bin/test_cuda_batch --gtest_filter='CudaBatch.*:-CudaBatch.ThroughputWhenAsked' \
  > "$OUT/batch_tests.log" 2>&1; echo "batch tests rc=$?"
grep -a -E '^\[ +(OK|FAILED|PASSED|SKIPPED) +\]|gpu batch|Failure|Which|Expected' "$OUT/batch_tests.log" | head -40
echo "tests done after ${SECONDS} s"
echo "done after ${SECONDS} s"
