#!/usr/bin/python3
"""The pour onto the pipe in both codes, on a few seeds each: what it leaves on
the pipe's top (spheres, mass, the heap's height) in LIGGGHTS 3.8 and in
sinterdem, with LIGGGHTS's law (cases/bench/pour_pipe.toml as written) and with
sinterdem's default forms of the same terms. Prints a table of means and
standard deviations over the seeds and writes it to pour_compare.csv.

  /usr/bin/python3 cases/bench/pour_compare.py [--seeds 3] [--bench DIR] [--out DIR]
"""
import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
# Primes above 10000, as LIGGGHTS's insertion seeds must be.
LIGGGHTS_SEEDS = [49979687, 32452867, 86028121, 15485867, 67867979]
RADIUS = 0.0025
DENSITY = 2500.0
# The bench's own heap region: a cylinder 52.5 mm across the axis, z -5 to 210 mm.
HEAP_R, HEAP_ZMIN, HEAP_ZMAX = 0.0525, -0.005, 0.21
# sinterdem's default forms of the three terms, for every law of the case.
DEFAULTS = []
for law in ["contact", "walls.0.contact", "walls.1.contact"]:
    DEFAULTS += [f'{law}.tangential_spring.cap="total"', f'{law}.rolling_friction.load="limit"',
                 f'{law}.rolling_friction.limiter="step"', f'{law}.rolling_friction.direction="rolling"']


def observe(spheres):
    """spheres: (x, y, z, r). Spheres, mass and height (top of the highest) on the pipe."""
    heap = [s for s in spheres
            if math.hypot(s[0], s[1]) < HEAP_R and HEAP_ZMIN < s[2] < HEAP_ZMAX]
    mass = sum(4 / 3 * math.pi * s[3] ** 3 * DENSITY for s in heap)
    height = max((s[2] + s[3] for s in heap), default=0.0)
    return {"spheres_in_box": len(spheres), "spheres_on_top": len(heap),
            "mass_on_top_g": 1000 * mass, "heap_height_mm": 1000 * height}


def run_liggghts(bench, seed, work):
    folder = os.path.join(work, f"liggghts_{seed}")
    shutil.rmtree(folder, ignore_errors=True)
    shutil.copytree(bench, folder)
    path = os.path.join(folder, "in.pour_pipe")
    text = open(path).read()
    text = re.sub(r"(fix ins all insert/rate/region seed )\d+", rf"\g<1>{seed}", text)
    open(path, "w").write(text)
    subprocess.run(["liggghts", "-in", "in.pour_pipe", "-log", "log.liggghts"], cwd=folder,
                   stdout=subprocess.DEVNULL, check=True)
    loop = re.search(r"Loop time of ([0-9.eE+-]+)", open(os.path.join(folder, "log.liggghts")).read())
    spheres = []
    lines = open(os.path.join(folder, "final.txt")).read().splitlines()
    start = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
    for line in lines[start:]:
        _, x, y, z, r = line.split()[:5]
        spheres.append((float(x), float(y), float(z), float(r)))
    out = observe(spheres)
    out["wall_s"] = float(loop.group(1)) if loop else float("nan")
    return out


def run_sinterdem(seed, work, name, sets):
    folder = os.path.join(work, f"{name}_{seed}")
    cmd = [os.path.join(ROOT, "build", "sinterdem"), "run", os.path.join(HERE, "pour_pipe.toml"),
           "--out", folder, "--force", "--quiet", "--set", f"run.seed={seed}"]
    for s in sets:
        cmd += ["--set", s]
    done = subprocess.run(cmd, check=True, capture_output=True, text=True)
    wall = re.search(r"in ([0-9.]+) s wall clock", done.stdout + done.stderr)
    spheres = []
    with open(os.path.join(folder, "particles.csv")) as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        for row in rows:
            spheres.append((float(row["x"]), float(row["y"]), float(row["z"]),
                            0.5 * float(row["diameter"])))
    out = observe(spheres)
    out["wall_s"] = float(wall.group(1)) if wall else float("nan")
    return out


def summary(runs, key):
    v = [r[key] for r in runs]
    mean = sum(v) / len(v)
    sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
    return mean, sd


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--bench", default=os.path.join(ROOT, "..", "shared", "bench", "liggghts_pour_pipe"))
    p.add_argument("--out", default=os.path.join(HERE, "results"))
    p.add_argument("--work", default="/tmp/sinterdem_pour_compare")
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    codes = {"LIGGGHTS 3.8": [], "sinterdem, LIGGGHTS's forms": [], "sinterdem, its default forms": []}
    for k in range(a.seeds):
        codes["LIGGGHTS 3.8"].append(run_liggghts(a.bench, LIGGGHTS_SEEDS[k], a.work))
        codes["sinterdem, LIGGGHTS's forms"].append(run_sinterdem(k + 1, a.work, "forms", []))
        codes["sinterdem, its default forms"].append(run_sinterdem(k + 1, a.work, "defaults", DEFAULTS))
        print(f"seed {k + 1} of {a.seeds} done", file=sys.stderr)
    keys = ["spheres_in_box", "spheres_on_top", "mass_on_top_g", "heap_height_mm", "wall_s"]
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "pour_compare.csv"), "w") as f:
        f.write("code,seeds," + ",".join(f"{k},{k}_sd" for k in keys) + "\n")
        print(f"{'code':32s}" + "".join(f"{k:>26s}" for k in keys))
        for code, runs in codes.items():
            cells = [summary(runs, k) for k in keys]
            f.write(f"{code},{len(runs)}," + ",".join(f"{m:.6g},{s:.3g}" for m, s in cells) + "\n")
            print(f"{code:32s}" + "".join(f"{m:>17.5g} ({s:6.2g})" for m, s in cells))
    # Speed, the two codes in turn on each seed (LIGGGHTS's loop time against
    # sinterdem's wall clock of the stepping, both on one thread).
    lg = [r["wall_s"] for r in codes["LIGGGHTS 3.8"]]
    sd = [r["wall_s"] for r in codes["sinterdem, LIGGGHTS's forms"]]
    ratios = sorted(a / b for a, b in zip(lg, sd))
    median = ratios[len(ratios) // 2] if len(ratios) % 2 else 0.5 * (
        ratios[len(ratios) // 2 - 1] + ratios[len(ratios) // 2])
    print(f"best: LIGGGHTS {min(lg):.3g} s, sinterdem {min(sd):.3g} s; "
          f"LIGGGHTS / sinterdem per seed {', '.join(f'{r:.2f}' for r in ratios)}; median {median:.2f}")


if __name__ == "__main__":
    main()
