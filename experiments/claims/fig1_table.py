#!/usr/bin/env python3
"""The main job's tables (scripts/run_main.sh): Figure 1's caption claim and the aliasing.

Reads <dir>/{panels,step,size}/metrics.csv and prints results/fig1_phantom/README.md.
"""
import csv
import sys
from pathlib import Path

PANELS = {"A": "DVR", "B": "max intensity", "C": "max gradient", "D": "MIP", "E": "MGMP"}


def rows(path):
    with open(path, newline="") as f:
        return {r["name"]: r for r in csv.DictReader(f) if r["role"] == "variant"}


def main():
    out = Path(sys.argv[1])
    panels, step, size = (rows(out / e / "metrics.csv") for e in ("panels", "step", "size"))
    b = float(panels["B"]["boundary_contrast"])
    c = float(panels["C"]["boundary_contrast"])
    print("# Figure 1 on the head phantom (the main job)\n")
    print("`bash scripts/run_main.sh` (configs/demo/fig1_panels.yaml, fig1_step.yaml, fig1_size.yaml)\n")
    print("![Figure 1](montage.png)\n")
    print("The caption's claim: cavities inside the skull, hidden with the max intensity measure (B),")
    print("are shown with the max gradient measure (C). Boundary contrast: the mean Michelson contrast")
    print("across the outline of the sinuses' footprint (the phantom's `sinus` label, its MIP from the")
    print("same view), 2 pixels either side (experiments/claims/boundary_contrast.h); 0 = not visible.\n")
    print("| panel | boundary contrast | PSNR step 0.5 vs 1/8 (dB) | PSNR 128³ vs 256³ (dB) |")
    print("|---|---|---|---|")
    for k, name in PANELS.items():
        print(f"| {k} {name} | {float(panels[k]['boundary_contrast']):.4f} | "
              f"{float(step[k]['psnr']):.1f} | {float(size[k]['psnr']):.1f} |")
    verdict = "holds" if c > 1.2 * b else "does not hold"
    print(f"\nC / B = {c / b:.2f}: the claim {verdict} (C above B by {100 * (c / b - 1):.0f} %).")
    mip = float(size["D"]["psnr"])
    print(f"MIP at 128³ against 256³: {mip:.1f} dB (target ≥ 34; the voxelised Shepp–Logan gave 26.6).")


if __name__ == "__main__":
    main()
