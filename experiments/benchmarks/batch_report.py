#!/usr/bin/python3
"""Turns ibatm_bench_batch's JSON into results/bench/batch.md and batch_time_vs_k.png.

usage: batch_report.py BATCH.json OUT_DIR
Every figure is the fastest repetition (the `_min` rows), wall and CPU time of the
benchmark's thread: the machines are shared, and the least disturbed run is the best
estimate (CPU time is the steadier of the two on a loaded host).
"""
import json, os, sys, datetime, platform

src, out_dir = sys.argv[1:3]
data = json.load(open(src))
rows = {}
for b in data["benchmarks"]:
    if b.get("aggregate_name") != "min":
        continue
    rows[b["run_name"].split("/iterations")[0]] = {"wall": b["real_time"], "cpu": b["cpu_time"],
                                                   "renders": int(b.get("renders", 0))}

def row(name):
    return rows[name]

lines = []
ctx = data.get("context", {})
lines.append("# One walk for many weight vectors: renderBatch against separate renders\n")
lines.append("The peers' 256³ Marschner–Lobb volume in the view of `configs/bench/peer_view_ml256.yaml` at "
             "256 × 256, ibatm with `max_intensity` and `max_gradient`, one thread, skipping on "
             "(`experiments/benchmarks/batch_bench.cpp`). Fastest of the repetitions; CPU time is the "
             "benchmark thread's. Produced by\n")
lines.append("    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DIBATM_BUILD_BENCHMARKS=ON")
lines.append("    cmake --build build -j2 --target ibatm_bench_batch")
lines.append("    build/ibatm_bench_batch --benchmark_out=batch.json --benchmark_out_format=json")
lines.append("    /usr/bin/python3 experiments/benchmarks/batch_report.py batch.json results/bench\n")
lines.append(f"Run {datetime.date.today().isoformat()} on {ctx.get('num_cpus', '?')} CPUs "
             f"({platform.machine()}), load average {ctx.get('load_avg', '?')} (a shared host: "
             "other developers built and ran tests meanwhile).\n")
lines.append("## Weight grids over max_intensity × max_gradient\n")
lines.append("| grid | renders | separate wall ms | batched wall ms | speed-up (wall) | separate CPU ms | batched CPU ms | speed-up (CPU) |")
lines.append("|---|---|---|---|---|---|---|---|")
for n in (11, 3):
    s, b = row(f"gridBench/separate/{n}"), row(f"gridBench/batched/{n}")
    lines.append(f"| {n} × {n} | {s['renders']} | {s['wall']:.0f} | {b['wall']:.0f} | {s['wall'] / b['wall']:.1f}× "
                 f"| {s['cpu']:.0f} | {b['cpu']:.0f} | {s['cpu'] / b['cpu']:.1f}× |")
lines.append("")
single = row("kBench/1")
lines.append("## Time against K (K weight vectors in one renderBatch call)\n")
lines.append(f"K = 1 is render() itself ({single['cpu']:.1f} ms CPU, {single['wall']:.0f} ms wall). "
             "Walks hold at most 128 renders (`kMembersPerWalk`): every K here is one walk.\n")
lines.append("| K | wall ms | CPU ms | CPU ms per render | K separate renders (K × K=1 CPU) | speed-up (CPU) |")
lines.append("|---|---|---|---|---|---|")
ks = sorted(int(k.split("/")[1]) for k in rows if k.startswith("kBench/"))
for k in ks:
    r = row(f"kBench/{k}")
    lines.append(f"| {k} | {r['wall']:.0f} | {r['cpu']:.1f} | {r['cpu'] / k:.2f} | {k * single['cpu']:.0f} "
                 f"| {k * single['cpu'] / r['cpu']:.1f}× |")
lines.append("")
steps = sorted(int(k.split("/")[2]) for k in rows if k.startswith("transferBench/batched/"))
if steps:
    lines.append("## Transfer functions instead of weights (dvr at 11 opacity scales)\n")
    lines.append("| step (voxels) | separate CPU ms | batched CPU ms | speed-up (CPU) | separate wall ms | batched wall ms |")
    lines.append("|---|---|---|---|---|---|")
    for st in sorted(steps, reverse=True):
        s_, b_ = row(f"transferBench/separate/{st}"), row(f"transferBench/batched/{st}")
        lines.append(f"| {st / 4:g} | {s_['cpu']:.0f} | {b_['cpu']:.0f} | {s_['cpu'] / b_['cpu']:.1f}× "
                     f"| {s_['wall']:.0f} | {b_['wall']:.0f} |")
    lines.append("")
chunks = sorted(int(k.split("/")[1]) for k in rows if k.startswith("chunkBench/"))
if chunks:
    lines.append("## Chunk size (the 121-point grid in walks of at most C renders)\n")
    lines.append("| C | walks | wall ms | CPU ms |")
    lines.append("|---|---|---|---|")
    for c in chunks:
        r = row(f"chunkBench/{c}")
        lines.append(f"| {c} | {-(-121 // c)} | {r['wall']:.0f} | {r['cpu']:.0f} |")
    lines.append("")
os.makedirs(out_dir, exist_ok=True)
open(os.path.join(out_dir, "batch.md"), "w").write("\n".join(lines))

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
cpu = [row(f"kBench/{k}")["cpu"] for k in ks]
wall = [row(f"kBench/{k}")["wall"] for k in ks]
ax.plot(ks, cpu, "o-", label="renderBatch, CPU time")
ax.plot(ks, wall, "s--", alpha=0.6, label="renderBatch, wall time (loaded host)")
ax.plot(ks, [k * single["cpu"] for k in ks], "k:", label="K separate renders (K × render() CPU)")
ax.set_xscale("log", base=2)
ax.set_yscale("log")
ax.set_xlabel("K (weight vectors)")
ax.set_ylabel("ms")
ax.set_title("256² peers' view, ibatm MI + MG, one thread")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(out_dir, "batch_time_vs_k.png"))
print("\n".join(lines))
