#!/usr/bin/python3
"""From a .vdb file to the first image: whole `ibatm render` processes on the smoke
volume as it is and padded with 4× empty space per axis (two inactive-valued active
voxels far out, as render_bench.cpp's sparseVdb does), framed alike.

    /usr/bin/python3 experiments/benchmarks/vdb_first_image.py --ibatm build/ibatm \\
        [--data-root ../shared/data] [--out results/bench] [--repeat 3]

Needs Debian's python3-openvdb to write the padded copy (into a temporary folder).
Writes vdb_first_image.json and vdb_first_image.md (best of --repeat runs).
"""
import argparse, json, os, shutil, subprocess, sys, tempfile, time

MODES = {
    "dvr": "{mode: dvr}",
    "mip": "{mode: mip}",
    "mi+mg": "{mode: ibatm, weights: {max_intensity: 1, max_gradient: 1}}",
}


def padded_copy(src, dst):
    import pyopenvdb as vdb
    grid = vdb.read(src, "density")
    lo, hi = grid.evalActiveVoxelBoundingBox()
    ext = [h - l + 1 for l, h in zip(lo, hi)]
    acc = grid.getAccessor()
    acc.setValueOn(tuple(l - e * 3 // 2 for l, e in zip(lo, ext)), 0.0)
    acc.setValueOn(tuple(h + e * 3 // 2 for h, e in zip(hi, ext)), 0.0)
    vdb.write(dst, grids=[grid])


def run(exe, cfg, stats):
    t0 = time.perf_counter()
    p = subprocess.Popen([exe, "render", cfg, "--stats", stats], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode()
    p.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"ibatm render {cfg} failed: {err}")
    return {"wall_s": wall, "peak_rss_bytes": usage.ru_maxrss * 1024, "stats": json.load(open(stats))}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ibatm", required=True)
    ap.add_argument("--data-root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..",
                                                         "shared", "data"))
    ap.add_argument("--out", default="results/bench")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    src = os.path.abspath(os.path.join(a.data_root, "smoke_arnold_usd_test0030.vdb"))  # the configs live elsewhere
    if not os.path.exists(src):
        sys.exit(f"no {src}: give --data-root")
    exe = os.path.abspath(a.ibatm)
    tmp = tempfile.mkdtemp(prefix="ibatm-vdb-")
    records = []
    try:
        padded = os.path.join(tmp, "smoke_padded.vdb")
        padded_copy(src, padded)
        for name, path, zoom in (("smoke", src, 1.0), ("smoke padded 4x", padded, 4.0)):
            for mode, compositing in MODES.items():
                cfg = os.path.join(tmp, "r.yaml")
                open(cfg, "w").write(
                    f"volume: {{path: {path}}}\n"
                    f"camera: {{type: orbit, azimuth: 30, elevation: 20, zoom: {zoom}, width: 512, height: 512}}\n"
                    "transfer_function: {preset: ramp, opacity_scale: 0.05}\n"
                    f"compositing: {compositing}\noutput: {{hdr: {tmp}/o.exr, ldr: {tmp}/o.png}}\n")
                runs = [run(exe, cfg, os.path.join(tmp, "s.json")) for _ in range(a.repeat)]
                best = min(runs, key=lambda r: r["wall_s"])
                records.append({"volume": name, "file_bytes": os.path.getsize(path), "mode": mode, **best})
                print(json.dumps(records[-1]), flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(a.out, exist_ok=True)
    json.dump(records, open(os.path.join(a.out, "vdb_first_image.json"), "w"), indent=1)
    lines = ["<!-- /usr/bin/python3 experiments/benchmarks/vdb_first_image.py " + " ".join(sys.argv[1:]) + " -->",
             "| volume | mode | whole process s | load | gradients | grids | render | peak RSS MiB | samples evaluated / nominal |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in records:
        s = r["stats"]
        lines.append(f"| {r['volume']} | {r['mode']} | {r['wall_s']:.3f} | {s.get('load_ms', 0):.0f} | "
                     f"{s.get('gradient_ms', 0):.0f} | {s.get('skip_grid_ms', 0):.0f} | {s.get('render_ms', 0):.0f} | "
                     f"{r['peak_rss_bytes'] / 2**20:.0f} | {s['samples_evaluated'] / max(1, s['samples_nominal']):.3f} |")
    open(os.path.join(a.out, "vdb_first_image.md"), "w").write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
