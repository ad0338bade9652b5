#!/usr/bin/python3
"""`ibatm run EXPERIMENT --force` end to end, builds side by side (interleaved, best of
N wall times), then each build's outputs compared with the first's: metrics.csv without
its time and hash columns, and every PNG and EXR byte for byte but for the EXR header's
capDate (the time it was written).

    sweep_end_to_end.py --build base=OLD/ibatm --build new=NEW/ibatm [--build ...]
                        [--runs 5] [--out DIR] [--experiment configs/ablations/weight_grid.yaml]
"""
import argparse, csv, os, re, resource, subprocess, sys, time

TIME_COLUMNS = {"config_hash", "render_ms", "batch", "batch_size", "batch_ms"}


def run(exe, experiment, out):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.monotonic()
    subprocess.run([exe, "run", experiment, "--force", "--out", out], check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.monotonic() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def blank(path):
    data = open(path, "rb").read()
    return re.sub(rb"capDate\0string\0....[^\0]{19}", b"capDate", data, count=1, flags=re.S)


def compare(a, b):
    rows = lambda d: list(csv.DictReader(open(os.path.join(d, "metrics.csv"))))
    ra, rb = rows(a), rows(b)
    bad = [] if len(ra) == len(rb) else [f"{len(ra)} rows vs {len(rb)}"]
    for x, y in zip(ra, rb):
        for k in x.keys() & y.keys() - TIME_COLUMNS:
            if x[k] != y[k]:
                bad.append(f"{x['name']} {k}: {x[k]} vs {y[k]}")
    images = 0
    for root, _, files in os.walk(a):
        for f in files:
            if f.endswith((".png", ".exr")) and not f.startswith("."):
                p = os.path.join(root, f)
                q = os.path.join(b, os.path.relpath(p, a))
                images += 1
                if not os.path.exists(q) or blank(p) != blank(q):
                    bad.append("image " + os.path.relpath(p, a))
    return len(ra), images, bad


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", action="append", required=True, help="LABEL=path/to/ibatm")
    ap.add_argument("--experiment", default="configs/ablations/weight_grid.yaml")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default="/tmp/ibatm_sweep_end_to_end")
    args = ap.parse_args()
    builds = [b.split("=", 1) for b in args.build]
    name = os.path.splitext(os.path.basename(args.experiment))[0]
    times = {label: [] for label, _ in builds}
    for i in range(args.runs):
        for label, exe in builds:
            wall, cpu = run(exe, args.experiment, os.path.join(args.out, label))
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
        n, images, bad = compare(os.path.join(args.out, first, name), os.path.join(args.out, label, name))
        print(f"{label} vs {first}: {n} rows, {images} images compared, {len(bad)} differences")
        for b in bad[:10]:
            print("  differs:", b)
        status |= 1 if bad else 0
    return status


if __name__ == "__main__":
    sys.exit(main())
