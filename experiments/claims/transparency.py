#!/usr/bin/python3
"""How transparent a render looks, from its HDR image (results/claims/README.md, Figures 2, 3).

For each out.exr of an `ibatm run` result folder, over the pixels its display image
covers (mean display value >= 0.05, the `coverage` rule): the mean accumulated opacity
alpha (the EXR's A; lower = more of each ray shows through), the mean HDR luminance
(the colour all samples of a ray contribute; ATM can exceed 1) and its 99th percentile
over the median (the dynamic range).

    transparency.py RESULT_DIR VARIANT... > table.md
"""
import sys
from pathlib import Path

import numpy as np
import OpenImageIO as oiio


def read(path):
    buf = oiio.ImageBuf(str(path))
    return np.asarray(buf.get_pixels(oiio.FLOAT))


def stats(folder):
    hdr = read(folder / "out.exr")
    display = read(folder / "out.png")
    covered = display[..., :3].mean(axis=2) >= 0.05
    lum = hdr[..., :3].mean(axis=2)[covered]
    alpha = hdr[..., 3][covered]
    return alpha.mean(), lum.mean(), np.percentile(lum, 99) / max(np.median(lum), 1e-9), covered.mean()


def main():
    root = Path(sys.argv[1])
    print("| variant | mean alpha | mean HDR luminance | p99 / median luminance | coverage |")
    print("|---|---|---|---|---|")
    for v in sys.argv[2:]:
        a, l, dr, c = stats(root / v)
        print(f"| {v} | {a:.3f} | {l:.3f} | {dr:.2f} | {c:.3f} |")


if __name__ == "__main__":
    main()
