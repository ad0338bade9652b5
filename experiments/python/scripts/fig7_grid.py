#!/usr/bin/python3
"""Figure 7 of Wan & Hansen 2010 from Python: the CT head with two measures mixed,
w_x max_intensity (columns) x w_y max_gradient (rows), plotted with matplotlib.

The same grid as configs/paper/fig7.yaml (its base config, weights and reference),
rendered with one Volume and one render_batch call, so the volume is loaded and its
gradients computed once. Each panel is labelled with its SSIM against the DVR panel
(both weights 0), as `ibatm run configs/paper/fig7.yaml` reports in metrics.csv.

    PYTHONPATH=build/python /usr/bin/python3 experiments/python/scripts/fig7_grid.py results/python/fig7_grid.png
"""
import argparse
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import ibatm  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
BASE = os.path.join(HERE, "..", "..", "..", "configs", "base", "headsq.yaml")
W_X = [0, 0.5, 1]      # max_intensity, as configs/paper/fig7.yaml
W_Y = [0, 1.5, 3]      # max_gradient


def load_volume(args):
    """The base config's CT head, or fig7.yaml's fallback (Shepp-Logan) without the data."""
    try:
        return ibatm.Volume.from_config(BASE, data_root=args.data_root), "headsq CT"
    except ibatm.ConfigError as e:
        if e.key != "volume.path":
            raise
        print("fig7_grid: %s; rendering the Shepp-Logan head instead" % e, file=sys.stderr)
        return ibatm.Volume.load(generator="shepp_logan", size=128), "Shepp-Logan (fallback)"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", default="fig7_grid.png", help="the plot (.png)")
    parser.add_argument("--size", type=int, default=384, help="panel width and height in pixels (fig7.yaml: 384)")
    parser.add_argument("--data-root", default="", help="where data: paths point")
    args = parser.parse_args()

    volume, name = load_volume(args)
    weights = [{"max_intensity": wx, "max_gradient": wy} for wy in W_Y for wx in W_X]
    renders = ibatm.render_batch(BASE, weights, volume=volume, compositing__mode="ibatm",
                                 camera__width=args.size, camera__height=args.size)
    reference = renders[0].display  # both weights 0: plain DVR

    fig, axes = plt.subplots(len(W_Y), len(W_X), figsize=(2.6 * len(W_X), 2.75 * len(W_Y)))
    for i, (w, r) in enumerate(zip(weights, renders)):
        ax = axes[i // len(W_X)][i % len(W_X)]
        ax.imshow(r.display)
        ssim = ibatm.compare(reference, r.display)["ssim"]
        ax.set_title("w_x %g, w_y %g\nSSIM %.4f" % (w["max_intensity"], w["max_gradient"], ssim), fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle("Figure 7: %s, w_x max_intensity x w_y max_gradient" % name, fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print("fig7_grid: wrote %s (%d renders of %s)" % (args.out, len(renders), volume.source))


if __name__ == "__main__":
    main()
