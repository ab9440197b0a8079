#!/usr/bin/python3
"""Angle of repose against adhesion force (the seed's Figure 2b), with replicates.

Runs cases/aor/aor_<d>mm.toml for every size, adhesion force and seed asked for
(skipping runs whose folder already holds a finished probe_aor.csv), then
collects the last row of each run's probe_aor.csv into results/sweep.csv and
draws results/aor_vs_adhesion.png with the measurements of measured.csv.

  /usr/bin/python3 cases/aor/sweep.py --sizes 8 --adhesion 0 3 6 9 12 15 --seeds 1 2
  /usr/bin/python3 cases/aor/sweep.py --collect-only

Also writes results/summary.csv: the mean and seed-to-seed sd per size,
variant and force.
"""
import argparse
import csv
import glob
import os
import re
import subprocess
import time
import tomllib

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


def run_duration(path):
    """The simulated time the run was asked for, from its case.resolved.toml."""
    resolved = os.path.join(path, "case.resolved.toml")
    if not os.path.exists(resolved):
        return None
    m = re.search(r"^duration = '([\d.eE+-]+) s'", open(resolved).read(), re.M)
    return float(m.group(1)) if m else None


def finished(path):
    """Whether the run's probe reached the duration its case asked for."""
    rows = read_rows(os.path.join(path, "probe_aor.csv"))
    duration = run_duration(path)
    return bool(rows) and duration is not None and float(rows[-1]["time_s"]) >= duration - 1e-3


def read_rows(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def case_mass(size, sets):
    """The mass (kg) the run inserts: its case file's insertions[0].mass, or the
    value a --set of it gives."""
    text = None
    for s in sets:
        if s.startswith("insertions[0].mass="):
            text = s.split("=", 1)[1].strip('"\'')
    if text is None:
        with open(os.path.join(HERE, f"aor_{size:g}mm.toml"), "rb") as f:
            text = tomllib.load(f)["insertions"][0]["mass"]
    m = re.fullmatch(r"\s*([\d.eE+-]+)\s*kg\s*", text)
    if not m:
        raise SystemExit(f"aor_{size:g}mm.toml: insertions[0].mass = {text!r}: expected a mass in kg")
    return float(m.group(1))


def stream_release(size, rate, sets):
    """--set values that feed the pipe from a stream instead of the hopper: the
    case's mass is inserted at `rate` kg/s in a cylinder just below the closed
    gate, as wide as the outlet, moving down at 1 m/s, as it would leave a
    hopper that discharges at that rate. The hopper and the gate stay in place,
    untouched. The run lasts the stream plus 0.7 s for the heap to come to rest."""
    mass = case_mass(size, sets)
    region = ('{ type = "cylinder", base = [0, 0, "315 mm"], radius = "49 mm", '
              'height = "30 mm" }')
    return [f"insertions[0].region={region}", f'insertions[0].mass_rate="{rate:g} kg/s"',
            f'run.duration="{mass / rate + 0.7:g} s"']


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


def collect():
    """The last row of every finished run (its probe reached its case's duration)."""
    rows = []
    for path in sorted(glob.glob(os.path.join(RESULTS, "aor_*mm_*mN*"))):
        m = re.match(r"aor_([\d.]+)mm_([\d.]+)mN(?:_seed(\d+))?(?:_(.+))?$", os.path.basename(path))
        if not m or not finished(path):
            continue
        probe = read_rows(os.path.join(path, "probe_aor.csv"))
        last = probe[-1]
        speed = ""
        log = os.path.join(path, "run.log")
        if os.path.exists(log):
            s = re.search(r"simulated \S+ s in ([\d.]+) s wall clock: (\S+) particle-steps/s",
                          open(log).read())
            speed = f"{s.group(1)},{s.group(2)}" if s else ","
        # A run whose folder holds no_heap.txt (written after looking at it:
        # why its pile is not an angle of repose) stays in sweep.csv, marked,
        # and out of the plot and the means.
        heap = not os.path.exists(os.path.join(path, "no_heap.txt"))
        rows.append({"diameter_mm": m.group(1), "adhesion_mN": m.group(2),
                     "seed": m.group(3) or "1", "variant": m.group(4) or "",
                     "time_s": last["time_s"], "aor_deg": last[list(last)[1]],
                     "spread_deg": last[list(last)[2]], "heap_particles": last["heap_particles"],
                     "wall_s": speed.split(",")[0] if speed else "",
                     "particle_steps_per_s": speed.split(",")[1] if speed else "",
                     "heap_formed": int(heap)})
    with open(os.path.join(RESULTS, "sweep.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["diameter_mm"])
        w.writeheader()
        w.writerows(rows)
    return rows


# The case files whose stiffness differs from the others' 5000 N/m.
STIFFNESS_NOTE = {"2": ", K 1250 N/m"}
LEVERS = {"": "contact radius (the cases' default)", "leverR": "particle radius"}
# The panels of the plot: (lever, release).
PANELS = [("", "hopper"), ("leverR", "hopper"), ("", "stream2")]


def lever_of(variant):
    return "leverR" if variant.endswith("leverR") else ""


def release_of(variant):
    """'stream<rate>' for runs fed from a stream (variant 'stream<rate>...'), else 'hopper'."""
    return variant.split("_")[0] if variant.startswith("stream") else "hopper"


def mass_of(variant):
    parts = [v for v in variant.split("_") if v and v != "leverR" and not v.startswith("stream")]
    return "_".join(parts)


def plot(rows):
    """One panel per PANELS entry (rolling-friction lever, release); per size the
    case's own mass, and 0.5 kg for 8 mm; other variants (stiffness, 1 or 4 kg)
    are in sweep.csv only."""
    measured = [r for r in csv.DictReader(l for l in open(os.path.join(HERE, "measured.csv"))
                                          if not l.startswith("#"))]
    fig, axes = plt.subplots(1, len(PANELS), figsize=(6 * len(PANELS), 4.8), sharey=True)
    colours = {"2": "tab:red", "4": "tab:green", "8": "tab:blue"}
    for ax, (lever, release) in zip(axes, PANELS):
        in_panel = [r for r in rows if lever_of(r["variant"]) == lever
                    and release_of(r["variant"]) == release]
        mine = [r for r in in_panel if r["heap_formed"] and mass_of(r["variant"]) in ("", "0.5kg")]
        series = sorted({(r["diameter_mm"], mass_of(r["variant"])) for r in mine},
                        key=lambda k: (float(k[0]), k[1]))
        for size, mass in series:
            pts = [r for r in mine if r["diameter_mm"] == size and mass_of(r["variant"]) == mass]
            forces = sorted({float(r["adhesion_mN"]) for r in pts})
            c = colours.get(size, "k")
            ax.scatter([float(r["adhesion_mN"]) for r in pts], [float(r["aor_deg"]) for r in pts],
                       color=c, s=14, alpha=0.5, marker="s" if mass else "o")
            values = [[float(r["aor_deg"]) for r in pts if float(r["adhesion_mN"]) == f]
                      for f in forces]
            means = [np.mean(v) for v in values]
            spread = [np.std(v, ddof=1) if len(v) > 1 else 0 for v in values]
            ax.errorbar(forces, means, yerr=spread, color=c, ls=":" if mass else "-", capsize=3,
                        label=f"model, {size} mm{', ' + mass.replace('kg', ' kg') if mass else ''}"
                              f"{STIFFNESS_NOTE.get(size, '')} (mean, sd of seeds)")
        # Runs without a heap (the hopper arched): an x on the axis, so that the
        # forces tried are seen.
        arched = [r for r in in_panel if not r["heap_formed"]
                  and mass_of(r["variant"]) in ("", "0.5kg")]
        for size in sorted({r["diameter_mm"] for r in arched}, key=float):
            ax.scatter([float(r["adhesion_mN"]) for r in arched if r["diameter_mm"] == size],
                       [2 for r in arched if r["diameter_mm"] == size], marker="x", s=40,
                       color=colours.get(size, "k"),
                       label=f"model, {size} mm: no heap, the hopper arched")
        for size in sorted(colours, key=float):
            meas = [float(m["angle_of_repose_deg"]) for m in measured
                    if m["model_diameter_mm"] == size]
            for k, value in enumerate(meas):
                ax.axhline(value, color=colours[size], ls="--", lw=1,
                           label=f"measured, {size} mm (Table 1)" if k == 0 else None)
        ax.set_ylim(0, 72)
        ax.set_xlabel("adhesion force (mN)")
        ax.set_title(f"{'hopper' if release == 'hopper' else 'stream at the outlet, ' + release[6:] + ' kg/s'}; "
                     f"lever: {LEVERS[lever]}", fontsize=10)
        ax.legend(fontsize=6, loc="upper left", ncol=2)
    axes[0].set_ylabel("angle of repose (degrees)")
    fig.suptitle("Angle of repose against adhesion (seed Figure 2b)")
    fig.tight_layout()
    fig.savefig(os.path.join(RESULTS, "aor_vs_adhesion.png"), dpi=140)


def summarise(rows):
    """Mean and seed-to-seed sd of the angle per size, variant and force:
    results/summary.csv, printed too."""
    groups = {}
    for r in (r for r in rows if r["heap_formed"]):
        groups.setdefault((float(r["diameter_mm"]), r["variant"], float(r["adhesion_mN"])), []).append(r)
    out = []
    for (size, variant, force), rs in sorted(groups.items()):
        angles = [float(r["aor_deg"]) for r in rs]
        out.append({"diameter_mm": f"{size:g}", "variant": variant, "adhesion_mN": f"{force:g}",
                    "seeds": len(angles), "mean_deg": f"{np.mean(angles):.1f}",
                    "sd_deg": f"{np.std(angles, ddof=1):.1f}" if len(angles) > 1 else "",
                    "heap_particles": "/".join(r["heap_particles"] for r in rs)})
    with open(os.path.join(RESULTS, "summary.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(out[0]) if out else ["diameter_mm"])
        w.writeheader()
        w.writerows(out)
    for o in out:
        print(",".join(str(v) for v in o.values()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=float, nargs="*", default=[])
    ap.add_argument("--adhesion", type=float, nargs="*", default=[0, 3, 6, 9, 12, 15])
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--set", action="append", default=[], help="more --set for every run")
    ap.add_argument("--variant", default="", help="suffix of the run folders (e.g. k10000)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--stream", type=float, default=0, metavar="KG_PER_S",
                    help="feed the pipe from a stream at this rate instead of the hopper "
                         "(variant 'stream<rate>')")
    ap.add_argument("--collect-only", action="store_true")
    a = ap.parse_args()
    if a.stream > 0:
        a.variant = f"stream{a.stream:g}" + (f"_{a.variant}" if a.variant else "")
    if not a.collect_only:
        for size in a.sizes:
            for force in a.adhesion:
                for seed in a.seeds:
                    if not finished(folder(size, force, seed, a.variant)):
                        sets = a.set + (stream_release(size, a.stream, a.set)
                                        if a.stream > 0 else [])
                        run(size, force, seed, a.variant, sets, a.threads)
    rows = collect()
    plot(rows)
    summarise(rows)
    print(f"{len(rows)} runs in {os.path.join(RESULTS, 'sweep.csv')}")


if __name__ == "__main__":
    main()
