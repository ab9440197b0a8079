#!/usr/bin/python3
"""The bar's effect on porosity, one row per model, from pairs of charging runs.

Each MODEL=BAR_DIR,NOBAR_DIR names the output folders of the charging case run
with and without its bar (`probe_porosity.csv` in each, its last sample);
MODEL=BAR_DIR,NOBAR_DIR;BAR_DIR,NOBAR_DIR... gives a model's runs of several
seeds, whose figures are then the mean (the bed's and the ratios' with each
seed's in brackets). For
each model it gives the mean porosity of the bed without the bar (every cell
inside the bed: porosity <= --bed-max), and, along the bar (cells with
x < --bar-end), the mean of three regions with and without the bar and their
ratio: the bar's own row in the slice through it ((ii), --bar-slice, default
k = 2; --bar-row, default j = 6; the bar's volume excluded), the row under it
there, and the bar's row beside it (slices (i) and (iii), --beside, default
k = 1 and 3). Prints a Markdown table and
writes --out as CSV.

  /usr/bin/python3 cases/charging/bar_effect.py \\
      "seed's law=results/bar,results/nobar" "built up=results/built_bar,results/built_nobar" \\
      --out results/bar_effect.csv
"""
import argparse
import csv
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from compare_porosity import last_sample  # noqa: E402  (cell -> (x, porosity) at the last time)


def mean(values):
    return sum(values) / len(values) if values else float("nan")


def region_means(with_bar, without, ks, row, bar_end, bed_max):
    pairs = [(with_bar[key][1], without[key][1]) for key in with_bar
             if key[1] == row and key[2] in ks and key in without and with_bar[key][0] < bar_end
             and math.isfinite(with_bar[key][1]) and without[key][1] <= bed_max]
    return mean([p[0] for p in pairs]), mean([p[1] for p in pairs]), len(pairs)


def figures(bar_dir, nobar_dir, a):
    """The time of the last sample and the ten figures of one pair of runs."""
    t, w = last_sample(bar_dir + "/probe_porosity.csv")
    _, n = last_sample(nobar_dir + "/probe_porosity.csv")
    out = [mean([v[1] for v in n.values() if v[1] <= a.bed_max])]
    for ks, j in (({a.bar_slice}, a.bar_row), ({a.bar_slice}, a.bar_row - 1),
                  (set(a.beside), a.bar_row)):
        mw, mn, _ = region_means(w, n, ks, j, a.bar_end, a.bed_max)
        out += [mw, mn, mw / mn]
    return t, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pairs", nargs="+", metavar="MODEL=BAR_DIR,NOBAR_DIR")
    ap.add_argument("--bar-row", type=int, default=6)
    ap.add_argument("--bar-slice", type=int, default=2, help="the slice k through the bar, (ii)")
    ap.add_argument("--beside", type=int, nargs="+", default=[1, 3], help="slices (i) and (iii)")
    ap.add_argument("--bar-end", type=float, default=0.3)
    ap.add_argument("--bed-max", type=float, default=0.65)
    ap.add_argument("--out")
    a = ap.parse_args()
    header = ["model", "t_s", "bed_without", "bar_row_with", "bar_row_without", "bar_row_ratio",
              "under_with", "under_without", "under_ratio", "beside_with", "beside_without",
              "beside_ratio"]
    table = []
    for pair in a.pairs:
        model, _, runs = pair.partition("=")
        if not runs or any("," not in r for r in runs.split(";")):
            raise SystemExit(f"bar_effect.py: {pair!r}: expected MODEL=BAR_DIR,NOBAR_DIR[;...]")
        per_seed = [figures(*r.split(",", 1), a) for r in runs.split(";")]
        t = per_seed[0][0]
        cols = list(zip(*[f[1] for f in per_seed]))
        table.append([model, f"{t:g}"] + [f"{mean(c):.3f}" for c in cols])
        cells = []
        for k, c in enumerate(cols):
            digits = 2 if k in (3, 6, 9) else 3
            text = f"{mean(c):.{digits}f}"
            if len(c) > 1 and k in (0, 3, 6, 9):  # the bed and the ratios, seed by seed
                text += " [" + ", ".join(f"{v:.{digits}f}" for v in c) + "]"
            cells.append(text)
        table[-1].append(cells)
    print("| model | bed without the bar | (ii) bar's row: with / without (ratio) | "
          "(ii) row under it | (i), (iii) bar's row |")
    print("| --- | --- | --- | --- | --- |")
    for r in table:
        c = r[-1]
        print(f"| {r[0]} | {c[0]} | {c[1]} / {c[2]} ({c[3]}) | {c[4]} / {c[5]} ({c[6]}) | "
              f"{c[7]} / {c[8]} ({c[9]}) |")
    table = [r[:-1] for r in table]
    if a.out:
        with open(a.out, "w", newline="") as f:
            csv.writer(f).writerows([header] + table)


if __name__ == "__main__":
    main()
