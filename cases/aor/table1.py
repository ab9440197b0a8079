#!/usr/bin/python3
"""The model against the seed's Table 1, one row per model version and size,
from the runs of the three-row study (table1/runs/): writes
results/table1.csv with the columns

  model, diameter_mm, measured_deg, model_deg, model_sd_deg, seeds,
  hopper_drained_fraction

A model version is what a run sets beyond the study's conditions, seed and
threads (the candidates and parameters switched on); "seed's model" when it
sets nothing. model_deg is the mean over the finished seeds of the last
angle_deg of probe_aor.csv, model_sd_deg their standard deviation.
hopper_drained_fraction is the share of the feed that left the release: the
mass the stream inserted over the mass asked for (with the hopper release,
what left the hopper).

  /usr/bin/python3 cases/aor/table1.py            # writes results/table1.csv
  /usr/bin/python3 cases/aor/table1.py --print    # and prints it
"""
import argparse
import csv
import glob
import math
import os
import re
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
STUDY = os.path.join(HERE, "table1")
DENSITY = 2500.0  # kg/m^3, aor_stream.toml's feed


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def overrides(run):
    """The run's --set values as key -> value (quotes and units kept)."""
    out = {}
    with open(os.path.join(run, "overrides.txt")) as f:
        for line in f:
            line = line.rstrip("\n")
            if "=" in line:
                key, value = line.split("=", 1)
                out[key] = value
    return out


def number(text):
    """The number of a value such as '"0.3 kg"' or '12'."""
    m = re.match(r'\s*"?\s*([-+\d.eE]+)', text)
    return float(m.group(1)) if m else math.nan


def model_name(study, sets):
    """The candidates and parameters a run switches on, as 'name = value unit'."""
    named = {c["key"]: (c["name"], c.get("unit", "")) for c in study.get("candidates", [])}
    named.update({p["key"]: (p["name"], p.get("unit", "")) for p in study.get("parameters", [])})
    parts = []
    for key, value in sets.items():
        if key in named:
            name, unit = named[key]
            parts.append(f"{name} = {number(value):g}" + (f" {unit}" if unit else ""))
    return ", ".join(sorted(parts)) or "seed's model"


def finished(run):
    return os.path.exists(os.path.join(run, "finished")) or os.path.exists(
        os.path.join(run, "particles.csv"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--print", action="store_true", help="print the table too")
    args = ap.parse_args()
    with open(os.path.join(STUDY, "study.toml"), "rb") as f:
        study = tomllib.load(f)
    measured = {float(r["model_diameter_mm"]): float(r["value"])
                for r in read_rows(os.path.join(STUDY, study["measurements"]))}
    condition_keys = {k for c in study["conditions"].values() for k in c["keys"]}
    groups = {}
    for run in sorted(glob.glob(os.path.join(STUDY, "runs", "*"))):
        if not finished(run) or not os.path.exists(os.path.join(run, "overrides.txt")):
            continue
        sets = overrides(run)
        d = number(sets["insertions.0.sizes.0.diameter"])
        probe = read_rows(os.path.join(run, "probe_aor.csv"))
        stats = read_rows(os.path.join(run, "stats.csv"))
        if not probe or not stats:
            continue
        extra = {k: v for k, v in sets.items()
                 if k not in condition_keys and k not in ("run.seed", "run.threads")}
        mass = DENSITY * math.pi / 6 * (d / 1000) ** 3 * float(stats[-1]["inserted"])
        drained = mass / number(sets["insertions.0.mass"])
        groups.setdefault((model_name(study, extra), d), []).append(
            (float(probe[-1]["angle_deg"]), drained))
    rows = []
    for (model, d), runs in sorted(groups.items(), key=lambda kv: (kv[0][0] != "seed's model",
                                                                    kv[0][0], kv[0][1])):
        angles = [a for a, _ in runs]
        mean = sum(angles) / len(angles)
        sd = (math.sqrt(sum((a - mean) ** 2 for a in angles) / (len(angles) - 1))
              if len(angles) > 1 else math.nan)
        rows.append({"model": model, "diameter_mm": f"{d:g}",
                     "measured_deg": f"{measured.get(d, math.nan):g}",
                     "model_deg": f"{mean:.2f}", "model_sd_deg": f"{sd:.2f}",
                     "seeds": len(angles),
                     "hopper_drained_fraction": f"{min(dr for _, dr in runs):.3f}"})
    out = os.path.join(HERE, "results", "table1.csv")
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["model", "diameter_mm", "measured_deg", "model_deg",
                                          "model_sd_deg", "seeds", "hopper_drained_fraction"])
        w.writeheader()
        w.writerows(rows)
    if args.print:
        with open(out) as f:
            print(f.read(), end="")
    print(f"wrote {out} ({len(rows)} rows)")


if __name__ == "__main__":
    main()
