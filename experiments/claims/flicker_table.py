#!/usr/bin/python3
"""§7's claim from the turntables (configs/claims/turntable_*.yaml): the table and the plot.

Reads RESULTS/turntable_{phantom,headsq,chest}/sequences.csv and writes
RESULTS/flicker.md (mean flicker of every measure on every turn: the phantom at each
noise level, the two CTs) and RESULTS/flicker.png (mean flicker against noise, one line
per measure, the CTs as markers).

    flicker_table.py RESULTS
"""
import csv
import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MEASURES = ["dvr", "max_intensity", "max_gradient", "gradient_increase", "intensity_increase",
            "intensity_difference", "depth"]


def read(path):
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    root = Path(sys.argv[1])
    phantom = read(root / "turntable_phantom" / "sequences.csv")
    noise = lambda c: float(re.search(r"volume\.noise=([0-9.]+)", c).group(1))  # noqa: E731
    levels = sorted({noise(r["condition"]) for r in phantom})
    table = {(r["variant"], noise(r["condition"])): r for r in phantom}
    cts = {name: {r["variant"]: r for r in read(root / f"turntable_{name}" / "sequences.csv")}
           for name in ("headsq", "chest")}
    cols = [f"phantom σ={l:g}" for l in levels] + [f"{n} CT" for n, rows in cts.items() if rows]
    out = ["| measure | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for m in MEASURES:
        cells = [f"{float(table[(m, l)]['mean_flicker']):.3f}" if (m, l) in table else "" for l in levels]
        cells += [f"{float(rows[m]['mean_flicker']):.3f}" if m in rows else "" for rows in cts.values() if rows]
        out.append(f"| {m} | " + " | ".join(cells) + " |")
    dvr_raw = [f"{float(table[('dvr', l)]['mean_flicker_raw']):.4f}" for l in levels if ('dvr', l) in table]
    dvr_raw += [f"{float(rows['dvr']['mean_flicker_raw']):.4f}" for rows in cts.values() if 'dvr' in rows]
    out.append("| (DVR's flicker_raw) | " + " | ".join(dvr_raw) + " |")
    # How spiky a turn is: its largest frame over its mean (a view-dependent artefact shows
    # as a peak at a few azimuths, e.g. where the rays line up with the voxel rows).
    out += ["", "Peak: the largest frame's flicker over the turn's mean.", "",
            "| measure | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    peak = lambda r: f"{float(r['max_flicker']) / float(r['mean_flicker']):.2f}"  # noqa: E731
    for m in MEASURES:
        cells = [peak(table[(m, l)]) if (m, l) in table else "" for l in levels]
        cells += [peak(rows[m]) if m in rows else "" for rows in cts.values() if rows]
        out.append(f"| {m} | " + " | ".join(cells) + " |")
    (root / "flicker.md").write_text("\n".join(out) + "\n")
    print("\n".join(out))

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for i, m in enumerate(MEASURES):
        ys = [float(table[(m, l)]["mean_flicker"]) for l in levels if (m, l) in table]
        line, = ax.plot(levels[:len(ys)], ys, marker="o", label=m)
        for j, (name, rows) in enumerate(cts.items()):
            if m in rows:
                ax.scatter([levels[-1] * (1.08 + 0.08 * j)], [float(rows[m]["mean_flicker"])],
                           marker="s^"[j], color=line.get_color())
    ax.set_xlabel("noise added to the phantom (σ, intensity units); squares: headsq CT, triangles: chest CT")
    ax.set_ylabel("mean flicker (DVR of the same turn = 1)")
    ax.set_title("Turntable flicker: mean |second temporal difference| / DVR's")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(root / "flicker.png", dpi=110)


if __name__ == "__main__":
    main()
