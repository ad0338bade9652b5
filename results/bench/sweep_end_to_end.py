#!/usr/bin/python3
"""`ibatm run EXPERIMENT --force` end to end, builds side by side (interleaved, best of
N wall times), then each build's outputs compared with the first's: metrics.csv without
its time and hash columns (and `samples`, which a shared walk reports for the walk: its
differences are counted apart), and every PNG and EXR pixel for pixel (read with
OpenImageIO in the file's own type). EXRs within --exr-tolerance (renderBatch's contract:
a shared walk is within 1e-6 of the separate render with skipping on) are counted apart.
Files need not be equal byte for byte: encoders' compression may differ.

    sweep_end_to_end.py --build base=OLD/ibatm --build new=NEW/ibatm [--build ...]
                        [--runs 5] [--out DIR] [--experiment configs/ablations/weight_grid.yaml]
                        [--exr-tolerance 1e-6] [--fresh]
"""
import argparse, csv, os, resource, shutil, subprocess, sys, time

import numpy as np
import OpenImageIO as oiio

TIME_COLUMNS = {"config_hash", "render_ms", "batch", "batch_size", "batch_ms"}
WALK_COLUMNS = {"samples"}  # the samples the shared walk evaluated


def run(exe, experiment, out, fresh):
    if fresh:  # nothing of an earlier run to reuse (plots, montage)
        shutil.rmtree(out, ignore_errors=True)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.monotonic()
    subprocess.run([exe, "run", experiment, "--force", "--out", out], check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.monotonic() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def pixels(path):
    buf = oiio.ImageBuf(path)
    return buf.get_pixels(buf.spec().format)


def compare(a, b, exr_tolerance=1e-6):
    """(rows, images, differences, walk-column differences, EXRs within the tolerance,
    largest EXR difference)."""
    rows = lambda d: list(csv.DictReader(open(os.path.join(d, "metrics.csv"))))
    ra, rb = rows(a), rows(b)
    bad = [] if len(ra) == len(rb) else [f"{len(ra)} rows vs {len(rb)}"]
    walk = 0
    for x, y in zip(ra, rb):
        for k in x.keys() & y.keys() - TIME_COLUMNS:
            if x[k] != y[k]:
                if k in WALK_COLUMNS:
                    walk += 1
                else:
                    bad.append(f"{x['name']} {k}: {x[k]} vs {y[k]}")
    images, exr_close, exr_max = 0, 0, 0.0
    for root, _, files in os.walk(a):
        for f in files:
            if f.endswith((".png", ".exr")) and not f.startswith("."):
                p = os.path.join(root, f)
                q = os.path.join(b, os.path.relpath(p, a))
                images += 1
                pa = pixels(p)
                pb = pixels(q) if os.path.exists(q) else None
                if pb is None or pa.shape != pb.shape:
                    bad.append("image " + os.path.relpath(p, a))
                elif not np.array_equal(pa, pb):
                    d = float(np.max(np.abs(pa.astype(np.float64) - pb)))
                    if f.endswith(".exr"):
                        exr_max = max(exr_max, d)
                    if f.endswith(".exr") and d <= exr_tolerance:
                        exr_close += 1
                    else:
                        bad.append(f"image {os.path.relpath(p, a)} (max difference {d:.3g})")
    return len(ra), images, bad, walk, exr_close, exr_max


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", action="append", required=True, help="LABEL=path/to/ibatm")
    ap.add_argument("--experiment", default="configs/ablations/weight_grid.yaml")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default="/tmp/ibatm_sweep_end_to_end")
    ap.add_argument("--exr-tolerance", type=float, default=1e-6)
    ap.add_argument("--fresh", action="store_true",
                    help="empty each build's output folder before each run (no plot or montage reused)")
    args = ap.parse_args()
    builds = [b.split("=", 1) for b in args.build]
    name = os.path.splitext(os.path.basename(args.experiment))[0]
    times = {label: [] for label, _ in builds}
    for i in range(args.runs):
        for label, exe in builds:
            wall, cpu = run(exe, args.experiment, os.path.join(args.out, label), args.fresh)
            times[label].append((wall, cpu))
            print(f"run {i + 1} {label}: {wall:.2f} s wall, {cpu:.2f} s cpu", flush=True)
    first = builds[0][0]
    best = {k: min(t[0] for t in v) for k, v in times.items()}
    for label in times:
        w = sorted(t[0] for t in times[label])
        c = sorted(t[1] for t in times[label])
        print(f"{label}: best {w[0]:.2f} s, median {w[len(w) // 2]:.2f} s wall; best {c[0]:.2f} s cpu; "
              f"{best[first] / best[label]:.2f}x {first} (best wall)")
    status = 0
    for label, _ in builds[1:]:
        n, images, bad, walk, close, exr_max = compare(os.path.join(args.out, first, name),
                                                       os.path.join(args.out, label, name), args.exr_tolerance)
        print(f"{label} vs {first}: {n} rows, {images} images compared, {len(bad)} differences;"
              f" {close} EXRs within {args.exr_tolerance:g} (largest {exr_max:.3g});"
              f" {walk} rows with other {'/'.join(sorted(WALK_COLUMNS))}")
        for b in bad[:10]:
            print("  differs:", b)
        status |= 1 if bad else 0
    return status


if __name__ == "__main__":
    sys.exit(main())
