#!/usr/bin/python3
"""The Python module's overhead over `ibatm render`, on the peers' 256^3 volume at 512^2.

For each mode, interleaved: `ibatm render configs/bench/peer_view_ml256.yaml --stats`
with the volume read from the peers' raw file (render_ms: the render alone), and
ibatm.render of the same config over one reused ibatm.Volume made from the same
file as a numpy array (the wall time of the whole call: config, preparation, render,
arrays; and, apart, of making the display image, which the command line does outside
render_ms too). Also checks that the two give the same bits. Prints a Markdown table.

    /usr/bin/python3 ../shared/peers/gen_ml.py 256 /tmp/peers
    PYTHONPATH=build/python /usr/bin/python3 experiments/python/scripts/bench_overhead.py \\
        --ibatm build/ibatm --raw /tmp/peers/ml256_f32.raw --runs 7
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import ibatm

HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.join(HERE, "..", "..", "..", "configs", "bench", "peer_view_ml256.yaml")
MODES = {
    "dvr": {"compositing.mode": "dvr"},
    "ibatm_mi_mg": {"compositing.mode": "ibatm", "compositing.weights": {"max_intensity": 1, "max_gradient": 1}},
}


def cli_render(exe, raw, overrides, work, threads):
    stats = os.path.join(work, "stats.json")
    hdr = os.path.join(work, "cli.exr")
    args = [exe, "render", CONFIG, "--quiet", "--stats", stats,
            "--set", "volume={path: %s, dims: [256, 256, 256], type: float32}" % raw,
            "--set", "output.hdr=%s" % hdr]
    if threads:
        args += ["--threads", str(threads)]
    for key, value in overrides.items():
        args += ["--set", "%s=%s" % (key, json.dumps(value))]
    subprocess.run(args, check=True)
    with open(stats) as f:
        return json.load(f)["render_ms"], hdr


def breakdown(volume, runs):
    """Best wall − render_ms of ibatm.render in steps from a minimal call to the benchmark's."""
    def best(config, vol, size, **more):
        b = float("inf")
        for _ in range(runs):
            start = time.perf_counter()
            r = ibatm.render(config, volume=vol, compositing__mode="dvr", camera__width=size, camera__height=size,
                             **more)
            b = min(b, (time.perf_counter() - start) * 1e3 - r.stats["render_ms"])
        return b
    tiny = ibatm.Volume.load(generator="sphere", size=8)
    inline = {"camera": {"type": "orbit"}}
    steps = [("a dict config, 1 pixel, an 8^3 volume", best(inline, tiny, 1)),
             ("the config file instead", best(CONFIG, tiny, 1)),
             ("the 256^3 volume instead", best(CONFIG, volume, 1)),
             ("512^2 pixels instead", best(CONFIG, volume, 512)),
             ("and no skip cells (sampling.skipping off)", best(CONFIG, volume, 512, sampling__skipping=False))]
    print("\n| call | wall − render_ms, best of %d (ms) |\n|---|---|" % runs)
    for name, ms in steps:
        print("| %s | %.2f |" % (name, ms))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ibatm", default="build/ibatm")
    parser.add_argument("--raw", default="/tmp/peers/ml256_f32.raw")
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--breakdown", action="store_true", help="also time the call's parts")
    args = parser.parse_args()

    data = np.fromfile(args.raw, np.float32).reshape(256, 256, 256)
    made = {}
    for copy in (True, None):
        start = time.perf_counter()
        volume = ibatm.Volume(data, copy=copy)
        made[copy] = (time.perf_counter() - start) * 1e3
    print("ibatm.Volume(array): %.1f ms (is_view %s); with copy=True: %.1f ms\n"
          % (made[None], volume.is_view, made[True]))
    print("| mode | `ibatm render` render_ms (best / median) | `ibatm.render` wall ms (best / median) "
          "| its render_ms (best) | wall − its render_ms (best) | overhead (best / median) | `.display` ms (best) "
          "| same bits |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        for mode, overrides in MODES.items():
            result = ibatm.render(CONFIG, volume=volume, overrides=overrides, threads=args.threads)  # prepares
            cli, wall, inner, display = [], [], [], []
            for _ in range(args.runs):
                ms, hdr = cli_render(args.ibatm, args.raw, overrides, work, args.threads)
                cli.append(ms)
                start = time.perf_counter()
                result = ibatm.render(CONFIG, volume=volume, overrides=overrides, threads=args.threads)
                wall.append((time.perf_counter() - start) * 1e3)
                inner.append(result.stats["render_ms"])
                start = time.perf_counter()
                result.display
                display.append((time.perf_counter() - start) * 1e3)
            same = ibatm.read_image(hdr).tobytes() == result.hdr.tobytes()
            print("| %s | %.1f / %.1f | %.1f / %.1f | %.1f | %.2f | %+.1f %% / %+.1f %% | %.1f | %s |" % (
                mode, min(cli), statistics.median(cli), min(wall), statistics.median(wall), min(inner),
                min(w - i for w, i in zip(wall, inner)),
                100 * (min(wall) / min(cli) - 1), 100 * (statistics.median(wall) / statistics.median(cli) - 1),
                min(display), "yes" if same else "NO"))
    if args.breakdown:
        breakdown(volume, 30)


if __name__ == "__main__":
    main()
