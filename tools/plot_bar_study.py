#!/usr/bin/python3
"""Draws a bar study (`sinterdem study`) side by side: for each variant, the
porosity of the bed's cross-section averaged along the bars (cells the bars
occupy outlined), and the gains against the bars' cross-section area.

  /usr/bin/python3 tools/plot_bar_study.py cases/bar_study/results \
      --out cases/bar_study/results/bar_study.png
"""
import argparse
import csv
import glob
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def last_map(path):
    rows = list(csv.DictReader(open(path)))
    t = max(float(r["time_s"]) for r in rows)
    return [r for r in rows if float(r["time_s"]) == t]


def section(rows, x_lo, x_hi):
    """Porosity averaged over the cells along x within [x_lo, x_hi], as (j, k)."""
    nj = 1 + max(int(r["j"]) for r in rows)
    nk = 1 + max(int(r["k"]) for r in rows)
    s = np.zeros((nj, nk))
    n = np.zeros((nj, nk))
    solid = np.zeros((nj, nk), dtype=bool)
    for r in rows:
        x = float(r["x_m"])
        e = float(r["porosity"])
        if x_lo <= x <= x_hi and math.isfinite(e):
            j, k = int(r["j"]), int(r["k"])
            s[j, k] += e
            n[j, k] += 1
            solid[j, k] |= int(r["excluded_subcells"]) > 0
    return np.where(n > 0, s / np.maximum(n, 1), np.nan), solid


def value(row, key):
    try:
        return float(row[key]), float(row[key + "_se"])
    except (ValueError, KeyError):
        return math.nan, math.nan


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results")
    ap.add_argument("--x-range", type=float, nargs=2, default=[-0.15, 0.15],
                    help="the stretch along the bars to average over, m")
    ap.add_argument("--out")
    a = ap.parse_args()
    table = list(csv.DictReader(open(os.path.join(a.results, "study.csv"))))
    n = len(table)
    cols = min(n, 6)
    rows_of_maps = math.ceil(n / cols)
    fig = plt.figure(figsize=(2.6 * cols, 2.9 * rows_of_maps + 3.6))
    grid = fig.add_gridspec(rows_of_maps + 1, cols, height_ratios=[1] * rows_of_maps + [1.3])
    image = None
    for m, row in enumerate(table):
        ax = fig.add_subplot(grid[m // cols, m % cols])
        maps = sorted(glob.glob(os.path.join(a.results, row["variant"], "seed*", "probe_porosity.csv")))
        if not maps:
            ax.set_axis_off()
            continue
        sections = [section(last_map(p), *a.x_range) for p in maps]
        mean = np.nanmean(np.array([s[0] for s in sections]), axis=0)
        solid = sections[0][1]
        image = ax.imshow(mean, origin="lower", cmap="viridis", vmin=0.4, vmax=0.8)
        for j, k in zip(*np.nonzero(solid)):
            ax.add_patch(plt.Rectangle((k - 0.5, j - 0.5), 1, 1, fill=False, ec="red", lw=1.5))
        for j in range(mean.shape[0]):
            for k in range(mean.shape[1]):
                if math.isfinite(mean[j, k]):
                    ax.text(k, j, f"{mean[j, k]:.2f}", ha="center", va="center", fontsize=7,
                            color="white" if mean[j, k] < 0.6 else "black")
        ax.set_title(f"{row['variant']}\n{float(row['area_mm2']):.0f} mm$^2$", fontsize=9)
        ax.set_xlabel("slice k (across)", fontsize=7)
        ax.set_ylabel("row j (up)", fontsize=7)
        ax.tick_params(labelsize=7)
    if image is not None:
        fig.colorbar(image, ax=fig.axes, shrink=0.5, label="porosity, averaged along the bar")
    ax = fig.add_subplot(grid[rows_of_maps, : max(1, cols // 2)])
    ax2 = fig.add_subplot(grid[rows_of_maps, max(1, cols // 2):]) if cols > 1 else ax
    for key, marker in (("gain_below", "o"), ("gain_beside", "s"), ("gain_above", "^"), ("gain_bar", "D")):
        pts = [(float(r["area_mm2"]), *value(r, key), r["variant"]) for r in table if r["bars"] != "0"]
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[0 if math.isnan(p[2]) else p[2] for p in pts],
                    fmt=marker, capsize=3, label=key.replace("gain_", ""), alpha=0.8)
    ax.axhline(1, color="grey", lw=0.8)
    ax.set_xlabel("cross-section of the bars, mm$^2$")
    ax.set_ylabel("porosity with / without bar")
    ax.legend(fontsize=7)
    pts = [(r["variant"], *value(r, "air_gain")) for r in table if r["bars"] != "0"]
    ax2.barh([p[0] for p in pts], [p[1] - 1 for p in pts], xerr=[0 if math.isnan(p[2]) else p[2] for p in pts],
             left=1, color="tab:blue", alpha=0.7)
    ax2.axvline(1, color="grey", lw=0.8)
    ax2.set_xlabel("air flow along the bars at equal pressure drop (Ergun), / without bar")
    ax2.tick_params(labelsize=7)
    fig.savefig(a.out or os.path.join(a.results, "bar_study.png"), dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    main()
