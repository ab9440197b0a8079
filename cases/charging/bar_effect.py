#!/usr/bin/python3
"""The bar's effect on porosity, one row per model, from pairs of charging runs.

Each MODEL=BAR_DIR,NOBAR_DIR names the output folders of the charging case run
with and without its bar (`probe_porosity.csv` in each, its last sample). For
each model it gives the mean porosity of the bed without the bar (every cell
inside the bed: porosity <= --bed-max), and, along the bar (cells with
x < --bar-end), the mean of three regions with and without the bar and their
ratio: the bar's own row in the slice through it ((ii), k = 2, row j = 6, the
bar's volume excluded), the row under it there (j = 5), and the bar's row
beside it (slices (i) and (iii), k = 1 and 3). Prints a Markdown table and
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pairs", nargs="+", metavar="MODEL=BAR_DIR,NOBAR_DIR")
    ap.add_argument("--bar-row", type=int, default=6)
    ap.add_argument("--bar-end", type=float, default=0.3)
    ap.add_argument("--bed-max", type=float, default=0.65)
    ap.add_argument("--out")
    a = ap.parse_args()
    header = ["model", "t_s", "bed_without", "bar_row_with", "bar_row_without", "bar_row_ratio",
              "under_with", "under_without", "under_ratio", "beside_with", "beside_without",
              "beside_ratio"]
    table = []
    for pair in a.pairs:
        if "=" not in pair or "," not in pair.split("=", 1)[1]:
            raise SystemExit(f"bar_effect.py: {pair!r}: expected MODEL=BAR_DIR,NOBAR_DIR")
        model, dirs = pair.split("=", 1)
        bar_dir, nobar_dir = dirs.split(",", 1)
        t, w = last_sample(bar_dir + "/probe_porosity.csv")
        _, n = last_sample(nobar_dir + "/probe_porosity.csv")
        bed = mean([v[1] for v in n.values() if v[1] <= a.bed_max])
        row = [model, f"{t:g}", f"{bed:.3f}"]
        for ks, j in (({2}, a.bar_row), ({2}, a.bar_row - 1), ({1, 3}, a.bar_row)):
            mw, mn, _ = region_means(w, n, ks, j, a.bar_end, a.bed_max)
            row += [f"{mw:.3f}", f"{mn:.3f}", f"{mw / mn:.2f}"]
        table.append(row)
    print("| model | bed without the bar | (ii) bar's row: with / without | (ii) row under it | "
          "(i), (iii) bar's row |")
    print("| --- | --- | --- | --- | --- |")
    for r in table:
        print(f"| {r[0]} | {r[2]} | {r[3]} / {r[4]} ({r[5]}) | {r[6]} / {r[7]} ({r[8]}) | "
              f"{r[9]} / {r[10]} ({r[11]}) |")
    if a.out:
        with open(a.out, "w", newline="") as f:
            csv.writer(f).writerows([header] + table)


if __name__ == "__main__":
    main()
