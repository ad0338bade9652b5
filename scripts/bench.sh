#!/usr/bin/env bash
# Speed, side by side in one run on this machine: the peers (../shared/peers: VTK's
# CPU ray caster, a plain trilinear kernel, the gather ceiling) and ibatm's Google
# Benchmark program on the same 512² view of the 256³ Marschner–Lobb volume, plus
# skipping on real CT and a sparse VDB. Writes results/bench/latest.{md,json}.
#   bash scripts/bench.sh            # everything (VTK needs python3-vtk9 + xvfb)
# Run nothing else meanwhile: the machines have 2 shared cores.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
peers=$root/../shared/peers
work=${IBATM_BENCH_WORK:-/tmp/ibatm-bench}
out=$root/results/bench
mkdir -p "$work" "$out"

bash scripts/setup.sh
cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DIBATM_BUILD_BENCHMARKS=ON \
  -DIBATM_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j "$(nproc)" --target ibatm_bench_render ibatm
# The same benchmark built for AVX2 without AVX-512 (the lane loops' AVX2 path).
cmake -S . -B build-bench-avx2 -G Ninja -DCMAKE_BUILD_TYPE=Release -DIBATM_BUILD_BENCHMARKS=ON \
  -DIBATM_BUILD_TESTS=OFF -DIBATM_NATIVE=OFF -DCMAKE_CXX_FLAGS=-march=x86-64-v3 >/dev/null
cmake --build build-bench-avx2 -j "$(nproc)" --target ibatm_bench_render

# --- the peers' volume and kernels ---------------------------------------------------
if [ ! -f "$work/ml256_f32.raw" ]; then
  (cd "$peers" && /usr/bin/python3 gen_ml.py 256 "$work" >/dev/null 2>&1 || true)
fi
g++ -O3 -march=native -fopenmp "$peers/plain_kernel.cpp" -o "$work/plain_kernel_vec"
g++ -O3 -march=native -fopenmp "$peers/gather_limit.cpp" -o "$work/gather_limit"

: > "$work/peers.jsonl"
for t in 1 2; do
  for m in comp mip; do
    r=$(OMP_NUM_THREADS=$t "$work/plain_kernel_vec" "$work/ml256_f32.raw" --kernel packet --mode $m --frames 10 --warmup 2)
    echo "{\"peer\":\"plain_kernel_packet_$m\",\"threads\":$t,\"run\":$r}" >> "$work/peers.jsonl"
  done
  g=$(OMP_NUM_THREADS=$t "$work/gather_limit" | tail -1 | sed -E 's/.* ([0-9.]+) M samples\/s.*/\1/')
  echo "{\"peer\":\"gather_limit\",\"threads\":$t,\"msps\":$g}" >> "$work/peers.jsonl"
done
if /usr/bin/python3 -c "import vtk" 2>/dev/null && command -v xvfb-run >/dev/null; then
  for dt in f32 u8; do
    r=$(xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 "$peers/vtk_bench.py" --data "$work" \
        --mapper fixed --blend composite --dtype $dt --frames 10 --warmup 2 2>/dev/null | tail -1)
    echo "{\"peer\":\"vtk_fixed_composite_$dt\",\"threads\":2,\"run\":$r}" >> "$work/peers.jsonl"
  done
fi

# --- ibatm ---------------------------------------------------------------------------
IBATM_DATA=${IBATM_DATA:-$root/../shared/data} build-bench/ibatm_bench_render \
  --benchmark_out="$work/ibatm.json" --benchmark_out_format=json >/dev/null

build-bench-avx2/ibatm_bench_render --benchmark_filter='^run/(dvr|mip|mida|ibatm_max_intensity|ibatm_max_intensity_max_gradient)/' \
  --benchmark_out="$work/ibatm_avx2.json" --benchmark_out_format=json >/dev/null

/usr/bin/python3 experiments/benchmarks/bench_report.py "$work/peers.jsonl" "$work/ibatm.json" \
  "$out/latest.md" "$out/latest.json" "$work/ibatm_avx2.json"
echo "wrote $out/latest.md"
