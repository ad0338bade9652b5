#!/usr/bin/python3
"""ctest claims.turntable_tiny: runs `ibatm run` on turntable_tiny.yaml and checks that
every sequence has its mp4 and GIF and every frame its flicker (DVR's mean flicker is 1).

    check_turntable.py IBATM OUT_DIR
"""
import csv
import math
import os
import subprocess
import sys

ibatm, out = sys.argv[1], sys.argv[2]
config = os.path.join(os.path.dirname(os.path.abspath(__file__)), "turntable_tiny.yaml")
subprocess.run([ibatm, "run", config, "--out", out, "--force"], check=True, stdout=subprocess.DEVNULL)
root = os.path.join(out, "turntable_tiny")
with open(os.path.join(root, "sequences.csv"), newline="") as f:
    sequences = list(csv.DictReader(f))
assert len(sequences) == 4, sequences  # 2 variants x 2 noise levels
for s in sequences:
    for key in ("video", "preview"):
        path = os.path.join(root, s[key])
        assert s[key] and os.path.getsize(path) > 0, (s["sequence"], key)
    with open(os.path.join(root, s["preview"]), "rb") as f:
        assert f.read(6) in (b"GIF87a", b"GIF89a"), s["preview"]
    if s["variant"] == "dvr":
        assert abs(float(s["mean_flicker"]) - 1) < 1e-9, s
with open(os.path.join(root, "metrics.csv"), newline="") as f:
    rows = [r for r in csv.DictReader(f) if r["role"] == "variant"]
assert len(rows) == 24, len(rows)
for r in rows:
    v = float(r["flicker"])
    assert math.isfinite(v) and v >= 0, r["name"]
with open(os.path.join(root, "index.html")) as f:
    assert ".gif" in f.read()
print("turntable_tiny: ok,", len(sequences), "sequences,", len(rows), "frames")
