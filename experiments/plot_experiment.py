#!/usr/bin/python3
"""Plots of an experiment's metrics.csv, called by `ibatm run` for each entry of the
experiment's `plots` list (experiments/experiment.h). Needs Debian's python3-matplotlib,
so it runs with /usr/bin/python3 (IBATM_PYTHON overrides).

    plot_experiment.py --csv results/X/metrics.csv --spec '{"kind": "curves", ...}' --out P.png
    plot_experiment.py --wait --spec ... --out P.png   # loads, then reads the csv's path from
                                                      # stdin (its end: exits, plotting nothing)

kinds (keys of the spec; scalars arrive as strings, true/false as booleans):
  curves   x: a column, or a glob ("compositing.weights.*") meaning the one matching
           column a row sets; y: metric columns, one subplot row each; panels: a column
           giving one subplot column per value; series: a column giving one line per
           value; style: a column giving one line style per value; label: a column
           annotated at each point; sort: the column ordering a line's points (default
           x); where: "column=value" or "column!=value" keeps only matching rows;
           log_x, log_y; title.
  heatmap  x, y: the two swept columns; metrics: one heatmap per metric; title.
Only rows with role "variant" are plotted. The PNG is written to a temporary name and
renamed, like every other output of a run.
"""
import argparse
import csv
import fnmatch
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_rows(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("role") == "variant"]
    if not rows:
        sys.exit(f"plot_experiment: {path} has no variant rows")
    return rows


def column_value(row, pattern):
    """The value of `pattern` in a row; a glob picks the first matching non-empty column."""
    if any(c in pattern for c in "*?["):
        for k, v in row.items():
            if k and fnmatch.fnmatchcase(k, pattern) and v != "":
                return v
        return ""
    return row.get(pattern, "")


def in_order(values):
    seen = []
    for v in values:
        if v not in seen:
            seen.append(v)
    return seen


def flag(spec, key):
    return spec.get(key) in (True, "true")


def keep(rows, where):
    if not where:
        return rows
    neg = "!=" in where
    col, val = where.split("!=" if neg else "=", 1)
    return [r for r in rows if (r.get(col, "") == val) != neg]


def plot_curves(rows, spec, out):
    rows = keep(rows, spec.get("where", ""))
    ys = spec["y"] if isinstance(spec["y"], list) else [spec["y"]]
    x_key = spec["x"]
    panel_key, series_key = spec.get("panels", ""), spec.get("series", "")
    style_key, label_key = spec.get("style", ""), spec.get("label", "")
    sort_key = spec.get("sort", "") or x_key
    panels = in_order(r.get(panel_key, "") for r in rows) if panel_key else [""]
    fig, axes = plt.subplots(len(ys), len(panels), figsize=(max(6.4, 4.2 * len(panels)), 3.2 * len(ys)),
                             squeeze=False, constrained_layout=True)
    styles = ["-", "--", ":", "-."]
    markers = ["o", "s", "^", "D", "v", "P", "X"]
    series_values = in_order(r.get(series_key, "") for r in rows) if series_key else [""]
    style_values = in_order(r.get(style_key, "") for r in rows) if style_key else [""]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, y_key in enumerate(ys):
        for j, panel in enumerate(panels):
            ax = axes[i][j]
            for si, s in enumerate(series_values):
                for ti, t in enumerate(style_values):
                    pts = [r for r in rows
                           if (not panel_key or r.get(panel_key, "") == panel)
                           and (not series_key or r.get(series_key, "") == s)
                           and (not style_key or r.get(style_key, "") == t)]
                    pts = [r for r in pts if not math.isnan(number(column_value(r, x_key)))
                           and not math.isnan(number(r.get(y_key, "")))]
                    if flag(spec, "log_y"):
                        pts = [r for r in pts if number(r[y_key]) > 0]  # exact matches cannot be drawn
                    if not pts:
                        continue
                    pts.sort(key=lambda r: number(column_value(r, sort_key)))
                    xs = [number(column_value(r, x_key)) for r in pts]
                    yv = [number(r[y_key]) for r in pts]
                    name = " ".join(v for v in (s, t) if v)
                    ax.plot(xs, yv, linestyle=styles[ti % len(styles)], marker=markers[si % len(markers)],
                            markersize=4, color=colours[si % len(colours)], label=name or None)
                    if label_key:
                        for r, xv, yy in zip(pts, xs, yv):
                            ax.annotate(r.get(label_key, ""), (xv, yy), fontsize=6, xytext=(2, 2),
                                        textcoords="offset points")
            if flag(spec, "log_x"):
                ax.set_xscale("log")
            if flag(spec, "log_y"):
                ax.set_yscale("log")
            ax.set_xlabel(x_key.replace("compositing.weights.*", "weight of the measure"))
            ax.set_ylabel(y_key)
            if panel:
                ax.set_title(panel, fontsize=10)
            ax.grid(True, alpha=0.3)
            if i == 0 and j == len(panels) - 1 and (series_key or style_key):
                ax.legend(fontsize=7)
    if spec.get("title"):
        fig.suptitle(spec["title"], fontsize=10)
    save(fig, out)


def plot_heatmap(rows, spec, out):
    x_key, y_key = spec["x"], spec["y"]
    metrics = spec["metrics"] if isinstance(spec["metrics"], list) else [spec["metrics"]]
    xs = sorted({number(r[x_key]) for r in rows})
    ys = sorted({number(r[y_key]) for r in rows})
    fig, axes = plt.subplots(1, len(metrics), figsize=(4.4 * len(metrics), 3.9), squeeze=False,
                             constrained_layout=True)
    for k, m in enumerate(metrics):
        grid = [[math.nan] * len(xs) for _ in ys]
        for r in rows:
            grid[ys.index(number(r[y_key]))][xs.index(number(r[x_key]))] = number(r.get(m, ""))
        ax = axes[0][k]
        im = ax.imshow(grid, origin="lower", cmap="viridis", aspect="auto",
                       extent=(xs[0] - 0.5 * step(xs), xs[-1] + 0.5 * step(xs),
                               ys[0] - 0.5 * step(ys), ys[-1] + 0.5 * step(ys)))
        fig.colorbar(im, ax=ax, shrink=0.85)
        ax.set_title(m)
        ax.set_xlabel(x_key.split(".")[-1])
        ax.set_ylabel(y_key.split(".")[-1])
    if spec.get("title"):
        fig.suptitle(spec["title"])
    save(fig, out)


def step(values):
    return (values[-1] - values[0]) / (len(values) - 1) if len(values) > 1 else 1.0


def save(fig, out):
    tmp = os.path.join(os.path.dirname(out) or ".", "." + os.path.basename(out) + ".tmp.%d.png" % os.getpid())
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--csv")
    ap.add_argument("--wait", action="store_true",
                    help="read the csv's path from stdin (ibatm run starts the script before the csv exists)")
    ap.add_argument("--spec", required=True, help="the plot's map from the experiment file, as JSON")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    if a.wait:
        a.csv = sys.stdin.readline().rstrip("\n")
        if not a.csv:
            return
    elif not a.csv:
        ap.error("--csv or --wait is required")
    spec = json.loads(a.spec)
    rows = read_rows(a.csv)
    {"curves": plot_curves, "heatmap": plot_heatmap}[spec.get("kind", "curves")](rows, spec, a.out)


if __name__ == "__main__":
    main()
