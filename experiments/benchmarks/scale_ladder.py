#!/usr/bin/python3
"""From file to first image, 64³ to 1024³: whole `ibatm render` processes on the peers'
view, with every phase, peak RSS and samples/s, and VTK's first image where it fits.

    /usr/bin/python3 experiments/benchmarks/scale_ladder.py --ibatm build/ibatm \\
        [--sizes 64,128,256,512,768,1024] [--types uint16,float32] [--vtk] [--out results/bench]

The volumes (Marschner–Lobb, as ../shared/peers/gen_ml.py makes them: f_M = 6, α = 0.25,
node-centred over [-1, 1]³) are generated into a temporary folder at run time and
removed afterwards; nothing big is written under the repository. Writes
scale_ladder.json (one record per render), scale_ladder.md (the table) and
scale_ladder_time.png / scale_ladder_memory.png (log–log against voxel count).
"""
import argparse, json, math, os, shutil, subprocess, sys, tempfile, time

import numpy as np

MODES = {
    "dvr": "{mode: dvr}",
    "mi+mg": "{mode: ibatm, weights: {max_intensity: 1, max_gradient: 1}}",
}


def marschner_lobb(n, path, dtype):
    """Writes n³ voxels slab by slab, so a 1024³ volume needs only a slab of memory."""
    fm, alpha = 6.0, 0.25
    axis = np.linspace(-1.0, 1.0, n)
    x, y = np.meshgrid(axis, axis, indexing="xy")  # x fastest in memory
    r2 = x * x + y * y
    rho = np.cos(2 * np.pi * fm * np.cos(np.pi * np.sqrt(r2) / 2))
    with open(path, "wb") as f:
        for z in axis:
            v = (1 - np.sin(np.pi * z / 2) + alpha * (1 + rho)) / (2 * (1 + alpha))
            if dtype == "uint16":
                f.write(np.round(v * 65535).astype("<u2").tobytes())
            else:
                f.write(v.astype("<f4").tobytes())


def config(raw, n, dtype, compositing, out_dir):
    # The peers' view (../shared/peers/view.py) scaled with the volume: the frame spans
    # 450/256 of the volume's side, so every size fills the image alike.
    zoom = (n - 1) * math.sqrt(3) / (450.0 * n / 256.0)
    return (f"volume: {{path: {raw}, dims: [{n}, {n}, {n}], type: {dtype}}}\n"
            "camera: {type: orbit, azimuth: 34.992020198558663, elevation: 18.143595793043954,\n"
            f"         projection: orthographic, zoom: {zoom:.12f}, width: 512, height: 512}}\n"
            "sampling: {step: 1.0, offset: 0.0}\n"
            "transfer_function: {preset: ramp, opacity_scale: 0.01}\n"
            f"compositing: {compositing}\n"
            f"output: {{hdr: {out_dir}/out.exr, ldr: {out_dir}/out.png}}\n")


def run_ibatm(exe, cfg_path, stats_path, extra):
    t0 = time.perf_counter()
    p = subprocess.Popen([exe, "render", cfg_path, "--stats", stats_path, *extra],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode()
    p.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        return {"error": err.strip()}
    stats = json.load(open(stats_path))
    return {"wall_s": wall, "peak_rss_bytes": usage.ru_maxrss * 1024, "stats": stats}


def run_vtk(raw, n):
    peers = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "peers")
    script = os.path.join(peers, "first_image.py")
    if not os.path.exists(script) or not shutil.which("xvfb-run"):
        return None
    out = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1024x768x24", "/usr/bin/python3", script, raw, str(n)],
                         capture_output=True, text=True)
    if out.returncode != 0:
        return {"error": out.stderr.strip().splitlines()[-1:] or ["failed"]}
    return json.loads(out.stdout.strip().splitlines()[-1])


def table(records):
    lines = ["| type | size | mode | whole process s | load | gradients | grids | render | rest | layout | peak RSS | B/voxel | M samples/s | VTK first image s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in records:
        if "error" in r:
            lines.append(f"| {r['type']} | {r['n']}³ | {r['mode']} | failed: {r['error'][:80]} |" + " |" * 10)
            continue
        s = r["stats"]
        phases = sum(s.get(k, 0) for k in ("load_ms", "gradient_ms", "skip_grid_ms", "render_ms", "bind_ms"))
        rest = r["wall_s"] * 1000 - phases
        msps = s["samples_nominal"] / s["render_ms"] / 1000 if s.get("render_ms") else 0
        vtk = r.get("vtk")
        vtk_s = f"{vtk['vtk_first_s']:.2f}" if vtk and "vtk_first_s" in vtk else ("-" if not vtk else "failed")
        lines.append(
            f"| {r['type']} | {r['n']}³ | {r['mode']} | {r['wall_s']:.2f} | {s.get('load_ms', 0):.0f} | "
            f"{s.get('gradient_ms', 0):.0f} | {s.get('skip_grid_ms', 0):.0f} | {s.get('render_ms', 0):.0f} | {rest:.0f} | "
            f"{s.get('gradient_layout', '-')} | {r['peak_rss_bytes'] / 2**30:.2f} GiB | "
            f"{r['peak_rss_bytes'] / r['n'] ** 3:.1f} | {msps:.0f} | {vtk_s} |")
    return "\n".join(lines)


def plots(records, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [r for r in records if "error" not in r]
    for what, key, ylabel, name in (
            ("time", lambda r: r["wall_s"], "whole process (s)", "scale_ladder_time.png"),
            ("memory", lambda r: r["peak_rss_bytes"] / 2**30, "peak RSS (GiB)", "scale_ladder_memory.png")):
        fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
        for t in sorted({r["type"] for r in ok}):
            for m in MODES:
                pts = sorted((r["n"] ** 3, key(r)) for r in ok if r["type"] == t and r["mode"] == m)
                if pts:
                    ax.plot(*zip(*pts), marker="o", label=f"ibatm {m}, {t}")
        if what == "time":
            vtk = sorted((r["n"] ** 3, r["vtk"]["vtk_first_s"]) for r in ok
                         if r.get("vtk") and "vtk_first_s" in r["vtk"] and r["mode"] == "dvr")
            if vtk:
                ax.plot(*zip(*vtk), marker="s", ls="--", color="k", label="VTK 9.1 first image (float32, shaded)")
        else:
            xs = sorted({r["n"] ** 3 for r in ok})
            ax.plot(xs, [x * 20 / 2**30 for x in xs], ls=":", color="grey", label="20 B/voxel")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("voxels")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out, name))
        plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ibatm", required=True)
    ap.add_argument("--sizes", default="64,128,256,512,768,1024")
    ap.add_argument("--types", default="uint16,float32")
    ap.add_argument("--modes", default=",".join(MODES))
    ap.add_argument("--vtk", action="store_true", help="VTK's first image too (float32, up to --vtk-max)")
    ap.add_argument("--vtk-max", type=int, default=512)
    ap.add_argument("--out", default="results/bench")
    ap.add_argument("--set", action="append", default=[], help="extra --set for ibatm render")
    a = ap.parse_args()
    exe = os.path.abspath(a.ibatm)
    os.makedirs(a.out, exist_ok=True)
    extra = [x for s in a.set for x in ("--set", s)]
    records = []
    tmp = tempfile.mkdtemp(prefix="ibatm-ladder-")
    try:
        for dtype in a.types.split(","):
            for n in (int(s) for s in a.sizes.split(",")):
                raw = os.path.join(tmp, f"ml{n}_{dtype}.raw")
                marschner_lobb(n, raw, dtype)
                subprocess.run(["cat", raw], stdout=subprocess.DEVNULL, check=True)  # in the page cache, as VTK sees it
                for mode in a.modes.split(","):
                    cfg = os.path.join(tmp, "r.yaml")
                    open(cfg, "w").write(config(raw, n, dtype, MODES[mode], tmp))
                    r = {"type": dtype, "n": n, "mode": mode, **run_ibatm(exe, cfg, os.path.join(tmp, "s.json"), extra)}
                    if a.vtk and dtype == "float32" and mode == "dvr" and n <= a.vtk_max:
                        r["vtk"] = run_vtk(raw, n)
                    records.append(r)
                    print(json.dumps(r), flush=True)
                os.remove(raw)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    json.dump(records, open(os.path.join(a.out, "scale_ladder.json"), "w"), indent=1)
    open(os.path.join(a.out, "scale_ladder.md"), "w").write(
        "<!-- /usr/bin/python3 experiments/benchmarks/scale_ladder.py " + " ".join(sys.argv[1:]) + " -->\n" +
        table(records) + "\n")
    plots(records, a.out)


if __name__ == "__main__":
    main()
