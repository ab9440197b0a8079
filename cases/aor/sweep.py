#!/usr/bin/python3
"""Angle of repose against adhesion force (the seed's Figure 2b), with replicates.

Runs cases/aor/aor_<d>mm.toml for every size, adhesion force and seed asked for
(skipping runs whose folder already holds a finished probe_aor.csv), then
collects the last row of each run's probe_aor.csv into results/sweep.csv and
draws results/aor_vs_adhesion.png with the measurements of measured.csv.

  /usr/bin/python3 cases/aor/sweep.py --sizes 8 --adhesion 0 3 6 9 12 15 --seeds 1 2
  /usr/bin/python3 cases/aor/sweep.py --collect-only
"""
import argparse
import csv
import glob
import os
import re
import subprocess
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
RESULTS = os.path.join(HERE, "results")


def folder(size, force, seed, extra):
    name = f"aor_{size:g}mm_{force:g}mN" + ("" if seed == 1 else f"_seed{seed}")
    return os.path.join(RESULTS, name + (f"_{extra}" if extra else ""))


def finished(path, duration):
    rows = read_rows(os.path.join(path, "probe_aor.csv"))
    return rows and abs(float(rows[-1]["time_s"]) - duration) < 1e-3


def read_rows(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def run(size, force, seed, extra, sets, threads):
    out = folder(size, force, seed, extra)
    case = os.path.join(HERE, f"aor_{size:g}mm.toml")
    cmd = [os.path.join(ROOT, "build", "sinterdem"), "run", case, "--out", out, "--force", "--quiet",
           "--set", f'contact.adhesion.force="{force:g} mN"', "--set", f"run.seed={seed}",
           "--set", f"run.threads={threads}"]
    for s in sets:
        cmd += ["--set", s]
    start = time.time()
    log = subprocess.run(cmd, capture_output=True, text=True)
    if log.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)}\n{log.stderr}")
    with open(os.path.join(out, "run.log"), "w") as f:
        f.write(" ".join(cmd) + "\n" + log.stdout)
    print(f"{out}: {time.time() - start:.0f} s")


def collect(duration):
    """The last row of every finished run (its probe reached the duration)."""
    rows = []
    for path in sorted(glob.glob(os.path.join(RESULTS, "aor_*mm_*mN*"))):
        m = re.match(r"aor_([\d.]+)mm_([\d.]+)mN(?:_seed(\d+))?(?:_(.+))?$", os.path.basename(path))
        probe = read_rows(os.path.join(path, "probe_aor.csv"))
        if not m or not probe or float(probe[-1]["time_s"]) < duration - 1e-3:
            continue
        last = probe[-1]
        speed = ""
        log = os.path.join(path, "run.log")
        if os.path.exists(log):
            s = re.search(r"simulated \S+ s in ([\d.]+) s wall clock: (\S+) particle-steps/s",
                          open(log).read())
            speed = f"{s.group(1)},{s.group(2)}" if s else ","
        rows.append({"diameter_mm": m.group(1), "adhesion_mN": m.group(2),
                     "seed": m.group(3) or "1", "variant": m.group(4) or "",
                     "time_s": last["time_s"], "aor_deg": last[list(last)[1]],
                     "spread_deg": last[list(last)[2]], "heap_particles": last[list(last)[-1]],
                     "wall_s": speed.split(",")[0] if speed else "",
                     "particle_steps_per_s": speed.split(",")[1] if speed else ""})
    with open(os.path.join(RESULTS, "sweep.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["diameter_mm"])
        w.writeheader()
        w.writerows(rows)
    return rows


def plot(rows):
    measured = [r for r in csv.DictReader(l for l in open(os.path.join(HERE, "measured.csv"))
                                          if not l.startswith("#"))]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = {"2": "tab:red", "4": "tab:green", "8": "tab:blue"}
    # The case files' own mass (8 mm: 4 kg, 4 mm: 0.5 kg) and the 0.5 kg runs of 8 mm.
    series = sorted({(r["diameter_mm"], r["variant"]) for r in rows if r["variant"] in ("", "0.5kg")},
                    key=lambda k: (float(k[0]), k[1]))
    for size, variant in series:
        pts = [r for r in rows if r["diameter_mm"] == size and r["variant"] == variant]
        forces = sorted({float(r["adhesion_mN"]) for r in pts})
        c = colours.get(size, "k")
        marker = "s" if variant else "o"
        ax.scatter([float(r["adhesion_mN"]) for r in pts], [float(r["aor_deg"]) for r in pts],
                   color=c, s=14, alpha=0.5, marker=marker)
        values = [[float(r["aor_deg"]) for r in pts if float(r["adhesion_mN"]) == f] for f in forces]
        means = [np.mean(v) for v in values]
        spread = [np.std(v, ddof=1) if len(v) > 1 else 0 for v in values]
        ax.errorbar(forces, means, yerr=spread, color=c, ls=":" if variant else "-", capsize=3,
                    label=f"model, {size} mm{', ' + variant.replace('kg', ' kg') if variant else ''}"
                          " (mean, sd of seeds)")
    for size in sorted({k[0] for k in series}, key=float):
        c = colours.get(size, "k")
        meas = [float(m["angle_of_repose_deg"]) for m in measured
                if m["model_diameter_mm"] == size]
        for k, value in enumerate(meas):
            ax.axhline(value, color=c, ls="--", lw=1,
                       label=f"measured, {size} mm (Table 1, two tests)" if k == 0 else None)
    ax.set_xlabel("adhesion force (mN)")
    ax.set_ylabel("angle of repose (degrees)")
    ax.legend(fontsize=8)
    ax.set_title("Angle of repose against adhesion (seed Figure 2b)")
    fig.tight_layout()
    fig.savefig(os.path.join(RESULTS, "aor_vs_adhesion.png"), dpi=140)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=float, nargs="*", default=[])
    ap.add_argument("--adhesion", type=float, nargs="*", default=[0, 3, 6, 9, 12, 15])
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--set", action="append", default=[], help="more --set for every run")
    ap.add_argument("--variant", default="", help="suffix of the run folders (e.g. k10000)")
    ap.add_argument("--duration", type=float, default=2.5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--collect-only", action="store_true")
    a = ap.parse_args()
    if not a.collect_only:
        for size in a.sizes:
            for force in a.adhesion:
                for seed in a.seeds:
                    if not finished(folder(size, force, seed, a.variant), a.duration):
                        run(size, force, seed, a.variant, a.set, a.threads)
    rows = collect(a.duration)
    plot(rows)
    print(f"{len(rows)} runs in {os.path.join(RESULTS, 'sweep.csv')}")


if __name__ == "__main__":
    main()
