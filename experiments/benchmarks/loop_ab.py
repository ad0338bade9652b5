#!/usr/bin/python3
"""The render loop of two `ibatm` binaries, A/B: every mode on the peers' view
(configs/bench/peer_view_ml256.yaml: 256³ Marschner–Lobb, 512², step 1), the two
binaries alternating (the order flips every repetition, so drift in the machine's speed
falls on both), best render_ms of each from `--stats`.

    /usr/bin/python3 experiments/benchmarks/loop_ab.py OLD/ibatm build/ibatm \\
        [--reps 7] [--threads 2] [--modes dvr,mi+mg] [--json ab.json]

Prints one line per mode: OLD ms, NEW ms, NEW/OLD. Run nothing else meanwhile.
"""
import argparse, json, os, subprocess, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.join(HERE, "..", "..", "configs", "bench", "peer_view_ml256.yaml")
MODES = {
    "dvr": "{mode: dvr}",
    "mip": "{mode: mip}",
    "mida": "{mode: mida}",
    "mgmp": "{mode: mgmp}",
    "mi": "{mode: ibatm, weights: {max_intensity: 1}}",
    "mi+mg": "{mode: ibatm, weights: {max_intensity: 1, max_gradient: 1}}",
    "all_six": "{mode: ibatm, weights: {max_intensity: 1, max_gradient: 1, gradient_increase: 1, "
               "intensity_increase: 1, intensity_difference: 1, depth: 1}}",
    "focus_context": "{mode: ibatm, weights: {focus_context: 1}}",
    "local_variance": "{mode: ibatm, weights: {local_variance: 1}}",
}


def render_ms(exe, compositing, threads, stats):
    subprocess.run([exe, "render", CONFIG, "--set", "compositing=" + compositing, "--stats", stats,
                    "--threads", str(threads)], check=True, capture_output=True)
    with open(stats) as f:
        return json.load(f)["render_ms"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--modes", default=",".join(MODES))
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    unknown = [m for m in a.modes.split(",") if m not in MODES]
    if unknown:
        ap.error(f"unknown mode(s) {', '.join(unknown)}; known: {', '.join(MODES)}")
    stats = os.path.join(tempfile.mkdtemp(prefix="loop-ab-"), "stats.json")
    results = {}
    for name in a.modes.split(","):
        best = {"old": float("inf"), "new": float("inf")}
        for r in range(a.reps):
            order = [("old", a.old), ("new", a.new)]
            for tag, exe in order if r % 2 == 0 else order[::-1]:
                best[tag] = min(best[tag], render_ms(exe, MODES[name], a.threads, stats))
        results[name] = best
        print(f"{name:16s} old {best['old']:8.1f} ms  new {best['new']:8.1f} ms  "
              f"new/old {best['new'] / best['old']:.3f}", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
