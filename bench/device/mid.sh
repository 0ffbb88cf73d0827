#!/usr/bin/env bash
# A device run for a middling amount of device time (~6 min): the GPU tests of bench/device/quick.sh,
# then the whole GPU batch test and the batch throughput table of issue 12 (sens_batch_bench: 10^3,
# 10^4, 10^5 trajectories, orders 1 and 2, the GPU batch against the CPU batch on all cores), with
# the NVRTC modules compiled in parallel first.   carry [".device"]; bash bench/device/mid.sh
set -uo pipefail
OUT=${OUT:-/tmp/sens-out}; mkdir -p "$OUT"
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/.device/unpack.sh" > "$OUT/unpack.log" 2>&1
export CMAKE_PREFIX_PATH=/tmp/deps/usr LD_LIBRARY_PATH=/tmp/deps/usr/lib/x86_64-linux-gnu SENS_CACHE_DIR=/tmp/sens-cache
{ nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv; lscpu | grep -E 'Model name|^CPU\(s\)'; } | tee "$OUT/machine.txt"
cmake -S "$root" -B /tmp/b -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 -DSENS_WITH_PYTHON=OFF > "$OUT/cfg.log" 2>&1 || { tail -20 "$OUT/cfg.log"; exit 1; }
ninja -C /tmp/b -j16 test_cuda test_cuda_batch sens_batch_bench sens_model_two_body sens_model_two_body_j2 sens_model_cr3bp > "$OUT/build.log" 2>&1 || { grep -a -E 'error|FAILED' -A3 "$OUT/build.log" | head -40; exit 1; }
echo "built after ${SECONDS} s"
arch=$(nvidia-smi --query-gpu=compute_cap --format=csv,noheader | head -n 1 | tr -d '.')
pids=""
for mo in two_body:1 two_body:2; do
  SENS_CUDA_PRECOMPILE=$arch SENS_CUDA_PRECOMPILE_ONLY=$mo /tmp/b/bin/test_cuda --gtest_filter=CudaNvrtc.PopulateCacheWhenAsked >> "$OUT/nvrtc.log" 2>&1 & pids="$pids $!"
done
# Every model's batch kernel (CudaBatch.AgreesWithDualAndHyperdualRowByRowOnEveryModel), in parallel.
# (Both methods: <model>:<order> is RK8(7)13M's, <model>:<order>:verner98 Verner's.)
for mo in two_body:1 two_body:2 two_body_j2:1 two_body_j2:2 cr3bp:1 cr3bp:2 orbit_raising:1 orbit_raising:2 shuttle_reentry:1 shuttle_reentry:2; do
  for m in "$mo" "$mo:verner98"; do
    SENS_CUDA_PRECOMPILE=$arch SENS_CUDA_PRECOMPILE_ONLY=$m /tmp/b/bin/test_cuda_batch --gtest_filter=CudaBatchNvrtc.PopulateCacheWhenAsked >> "$OUT/nvrtc.log" 2>&1 & pids="$pids $!"
  done
done
for p in $pids; do wait $p; done
echo "modules compiled after ${SECONDS} s"
cd /tmp/b
timeout ${BATCH_TEST_TIMEOUT:-150} ./bin/test_cuda_batch --gtest_filter='-CudaBatchNvrtc.*:CudaBatch.ThroughputWhenAsked' > "$OUT/batch.log" 2>&1; echo "batch tests rc=$?"
grep -a -E '^\[ +(OK|FAILED|PASSED|SKIPPED) +\]|gpu batch|Failure|Which|Expected' "$OUT/batch.log" | head -40
timeout ${CUDA_TEST_TIMEOUT:-100} ./bin/test_cuda --gtest_filter='Cuda.HundredRevolutions*:Cuda.PerStepMaps*' > "$OUT/cuda.log" 2>&1; echo "cuda tests rc=$?"
grep -a -E '^\[ +(OK|FAILED|PASSED|SKIPPED) +\]|100 revs|Failure|Which' "$OUT/cuda.log" | head -20
echo "tests done after ${SECONDS} s"
timeout ${BATCH_BENCH_TIMEOUT:-180} ./bin/sens_batch_bench ${BATCH_BENCH_ARGS:---sizes=1000,10000,100000 --orders=1,2 --threads=$(nproc) --repeat=1 --csv=$OUT/batch.csv} 2>&1 | tee "$OUT/batch_bench.log"
echo "done after ${SECONDS} s"
