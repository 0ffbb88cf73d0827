#!/usr/bin/env bash
# A short device check (little device time left): builds the GPU tests only, runs the GPU batch's
# two_body tests and the per-step 100-revolution test.   carry [".device"]; bash bench/device/quick.sh
set -uo pipefail
OUT=${OUT:-/tmp/sens-out}; mkdir -p "$OUT"
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/.device/unpack.sh" > "$OUT/unpack.log" 2>&1
export CMAKE_PREFIX_PATH=/tmp/deps/usr LD_LIBRARY_PATH=/tmp/deps/usr/lib/x86_64-linux-gnu SENS_CACHE_DIR=/tmp/sens-cache
nvidia-smi --query-gpu=name --format=csv,noheader
cmake -S "$root" -B /tmp/b -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 -DSENS_WITH_PYTHON=OFF > "$OUT/cfg.log" 2>&1 || { tail -20 "$OUT/cfg.log"; exit 1; }
ninja -C /tmp/b -j16 test_cuda test_cuda_batch sens_model_two_body ${QUICK_BENCH:+sens_batch_bench} > "$OUT/build.log" 2>&1 || { grep -a -E 'error|FAILED' -A3 "$OUT/build.log" | head -40; exit 1; }
echo "built after ${SECONDS} s"
cd /tmp/b
timeout 200 ./bin/test_cuda_batch --gtest_filter='CudaBatch.TwoBodyWithAGivenFirstStep*:CudaBatch.FailingRows*:CudaBatch.ManyTrajectoriesPerThread' > "$OUT/batch.log" 2>&1; echo "batch rc=$?"
grep -a -E '^\[ +(OK|FAILED|PASSED|SKIPPED) +\]|gpu batch|Failure|Which|Expected' "$OUT/batch.log" | head -30
timeout 150 ./bin/test_cuda --gtest_filter='Cuda.HundredRevolutions*' > "$OUT/cuda.log" 2>&1; echo "cuda rc=$?"
grep -a -E '^\[ +(OK|FAILED|PASSED|SKIPPED) +\]|100 revs|Failure|Which' "$OUT/cuda.log" | head -20
if [ -n "${QUICK_BENCH:-}" ]; then  # QUICK_BENCH=1: the batch throughput at 10^4 and 10^5 rows as well
  timeout ${BATCH_BENCH_TIMEOUT:-120} ./bin/sens_batch_bench --sizes=10000,100000 --orders=1,2 --threads=$(nproc) --repeat=1 --csv=$OUT/batch.csv 2>&1 | tee "$OUT/batch_bench.log"
fi
echo "done after ${SECONDS} s"
