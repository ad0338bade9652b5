"""Writes an N³ raw volume (Marschner-Lobb-like, smooth) for the memory measurements.

    /usr/bin/python3 results/bench/make_volume.py N TYPE OUT.raw   (TYPE: uint16 | float32)

Generated at measurement time into /tmp; never committed.
"""
import sys

import numpy as np

n, kind, out = int(sys.argv[1]), sys.argv[2], sys.argv[3]
x = np.linspace(-1, 1, n, dtype=np.float32)
with open(out, "wb") as f:
    for z in x:  # one slab at a time: the generator holds two slabs, not the volume
        yy, xx = np.meshgrid(x, x, indexing="ij")
        r = np.sqrt(xx * xx + yy * yy)
        v = (1 - np.sin(np.pi * z / 2) + 0.25 * (1 + np.cos(2 * np.pi * 6 * np.cos(np.pi * r / 2)))) / 2.5
        v = np.clip(v, 0, 1)
        if kind == "uint16":
            f.write((v * 65535).astype("<u2").tobytes())
        else:
            f.write(v.astype("<f4").tobytes())
