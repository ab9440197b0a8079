#!/usr/bin/python3
"""Measurements made by another code: LIGGGHTS 3.8 pours 2000 spheres of 5 mm
onto an 80 mm square plate from three drop heights, on three seeds, for a
reference material and for variants with one hidden change each, and writes
each data set as a measurements CSV for sinterdem's study commands.

  /usr/bin/python3 cases/crosscode/make_measurements.py [--seeds 3] [--variants reference ...]
      [--count 2000] [--drops 60 120 200] [--out DIR]

Writes liggghts/in.plate_<variant>_<drop>_<seed> (the inputs as run),
liggghts_runs/<variant>.csv (every run's values) and <variant>.csv (mean and standard
error over the seeds, per drop height and observable)."""
import argparse
import math
import os
import re
import shutil
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
SEEDS = [49979687, 32452867, 86028121, 15485867, 67867979, 104729, 1299709, 179424673]
DROPS_MM = [60, 120, 200]
RADIUS, DENSITY = 0.0025, 2500.0
# What lies on the plate: centres within 45 mm of its middle in x and y, above z = -5 mm.
PLATE_HALF, PLATE_ZMIN = 0.045, -0.005

# The law of shared/bench/liggghts_pour_pipe (hooke/stiffness, tangential
# history, rolling cdt, absolute damping; kn 585.9375 N/m, e = 0.3, friction
# 0.5, rolling 0.2), type 1 the spheres, type 2 the plate. Each variant
# changes one thing, which the model studied does not have in that form.
VARIANTS = {
    "reference": {},
    # LIGGGHTS's sjkr cohesion between the spheres: F = k A while they overlap,
    # A the area of the overlap's circle (about 2 pi R* delta), k = 4.5e4 J/m^3:
    # 2 pi k R* = 353 N/m against k_n = 586 N/m (at 1.5e5 the pull would beat
    # the spring and the spheres merge). No force at a gap: no pull-off.
    "cohesion": {"cohesion": 4.5e4},
    # The plate's friction 0.2 in place of 0.5.
    "slippery_plate": {"plate_friction": 0.2},
    # The reference again, on three other seeds: a repeat that must say nothing new.
    "reference_repeat": {"seeds_from": 3},
}

TEMPLATE = """# LIGGGHTS 3.8: {count} spheres of 5 mm poured onto an 80 mm square plate from
# {drop} mm (the insertion cylinder's base); variant {variant}; made by
# cases/crosscode/make_measurements.py. SI units.
atom_style      granular
atom_modify     map array
boundary        f f f
newton          off
communicate     single vel yes
units           si
region          box block -0.2 0.2 -0.2 0.2 -0.06 0.3 units box
create_box      2 box
neighbor        0.002 bin
neigh_modify    delay 0
fix m1 all property/global youngsModulus peratomtype 5e+06 5e+06
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix m3 all property/global kn peratomtypepair 2 585.938 585.938 585.938 585.938
fix m4 all property/global kt peratomtypepair 2 167.411 167.411 167.411 167.411
fix m5 all property/global gamman_abs peratomtypepair 2 0.156702 0.22161 0.22161 0.22161
fix m6 all property/global gammat_abs peratomtypepair 2 0.044772 0.0633172 0.0633172 0.0633172
fix m7 all property/global coefficientFriction peratomtypepair 2 0.5 {pw_friction} {pw_friction} {pw_friction}
fix m8 all property/global coefficientRollingFriction peratomtypepair 2 0.2 0.2 0.2 0.2
{cohesion_property}
pair_style      gran model hooke/stiffness tangential history{cohesion_model} rolling_friction cdt absolute_damping on
pair_coeff      * *
timestep        3.91e-05
fix             grav all gravity 9.81 vector 0.0 0.0 -1.0
fix plate all mesh/surface file ../geometry/plate.stl type 2
fix walls all wall/gran model hooke/stiffness tangential history rolling_friction cdt mesh n_meshes 1 meshes plate absolute_damping on
fix delpl all mesh/surface file ../geometry/delete_plane.stl type 2
fix outflow all massflow/mesh mesh delpl count once vec_side 0. 0. 1. delete_atoms yes
fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500.0 radius constant 0.0025
fix pdd1 all particledistribution/discrete 32452843 1 pts1 1.0
region ins cylinder z 0.0 0.0 0.025 {zlo} {zhi} units box
fix ins all insert/rate/region seed {seed} distributiontemplate pdd1 nparticles {count} particlerate 2000 insert_every 1279 overlapcheck yes all_in yes vel constant 0.0 0.0 -0.5 region ins ntry_mc 10000
fix integr all nve/sphere
thermo_style    custom step atoms ke
thermo          1279
thermo_modify   lost ignore norm no
run             {steps}
write_dump      all custom {dump} id x y z radius
"""


def liggghts_input(variant, drop_mm, seed, count=2000, steps=38363):
    v = VARIANTS[variant]
    coh = v.get("cohesion")
    return TEMPLATE.format(
        count=count, drop=drop_mm, variant=variant, seed=seed, steps=steps,
        pw_friction=v.get("plate_friction", 0.5),
        cohesion_property=(f"fix m9 all property/global cohesionEnergyDensity peratomtypepair 2 "
                           f"{coh} 0 0 0" if coh else ""),
        cohesion_model=" cohesion sjkr" if coh else "",
        zlo=drop_mm / 1000, zhi=drop_mm / 1000 + 0.04,
        dump=f"final_{variant}_{drop_mm}_{seed}.txt")


def observe(dump):
    lines = open(dump).read().splitlines()
    start = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
    mass, top = 0.0, float("nan")
    for line in lines[start:]:
        _, x, y, z, r = (float(c) for c in line.split()[:5])
        if abs(x) < PLATE_HALF and abs(y) < PLATE_HALF and z > PLATE_ZMIN:
            mass += 4 / 3 * math.pi * r ** 3 * DENSITY
            top = z + r if math.isnan(top) else max(top, z + r)
    return {"mass_g": 1000 * mass, "top_mm": 1000 * top}


def run(variant, drop_mm, seed, count=2000, steps=38363, folder=os.path.join(HERE, "liggghts")):
    os.makedirs(folder, exist_ok=True)
    for mesh in ["plate.stl", "delete_plane.stl"]:  # the inputs name ../geometry/
        target = os.path.join(folder, "..", "geometry", mesh)
        if not os.path.exists(target):
            os.makedirs(os.path.dirname(target), exist_ok=True)
            shutil.copy(os.path.join(HERE, "geometry", mesh), target)
    name = f"in.plate_{variant}_{drop_mm}_{seed}"
    with open(os.path.join(folder, name), "w") as f:
        f.write(liggghts_input(variant, drop_mm, seed, count, steps))
    subprocess.run(["liggghts", "-in", name, "-log", f"log.{variant}_{drop_mm}_{seed}"],
                   cwd=folder, stdout=subprocess.DEVNULL, check=True)
    dump = os.path.join(folder, f"final_{variant}_{drop_mm}_{seed}.txt")
    out = observe(dump)
    os.remove(dump)
    os.remove(os.path.join(folder, f"log.{variant}_{drop_mm}_{seed}"))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--variants", nargs="*", default=list(VARIANTS))
    p.add_argument("--count", type=int, default=2000)
    p.add_argument("--drops", type=int, nargs="*", default=DROPS_MM)
    p.add_argument("--out", default=HERE, help="where the CSVs go (the inputs: OUT/liggghts)")
    p.add_argument("--summaries-only", action="store_true",
                   help="write the data sets again from OUT/liggghts_runs/*.csv, running nothing")
    a = p.parse_args()
    if a.summaries_only:
        summaries_from_runs(a.out)
        return
    os.makedirs(os.path.join(a.out, "liggghts_runs"), exist_ok=True)
    for variant in a.variants:
        rows = []
        for drop in a.drops:
            first = VARIANTS[variant].get("seeds_from", 0)
            for seed in SEEDS[first : first + a.seeds]:
                rows.append((drop, seed, run(variant, drop, seed, a.count,
                                             folder=os.path.join(a.out, "liggghts"))))
                print(variant, drop, seed, rows[-1][2], flush=True)
        with open(os.path.join(a.out, "liggghts_runs", f"{variant}.csv"), "w") as f:
            f.write("drop_mm,seed,mass_g,top_mm\n")
            for drop, seed, o in rows:
                f.write(f"{drop},{seed},{o['mass_g']:.6g},{o['top_mm']:.6g}\n")
        write_summary(a.out, variant, rows, a.drops)


def write_summary(out, variant, rows, drops):
    """<variant>.csv: per drop and observable the mean over the seeds, and its
    standard error from the seed-to-seed deviation pooled over the drop
    heights (a deviation from two or three seeds alone is itself uncertain by
    half its size; pooled over three drops it has three times the degrees of
    freedom)."""
    seeds = len([1 for d, _, _ in rows if d == drops[0]])
    with open(os.path.join(out, f"{variant}.csv"), "w") as f:
        f.write(f"# LIGGGHTS 3.8, variant {variant}: mean over {seeds} seeds and its standard "
                f"error, the seeds' deviation pooled over the drop heights (make_measurements.py)\n")
        f.write("observable,drop_mm,value,uncertainty,source\n")
        for obs in ["mass_g", "top_mm"]:
            means = {d: sum(o[obs] for dd, _, o in rows if dd == d) / seeds for d in drops}
            ss = sum((o[obs] - means[d]) ** 2 for d, _, o in rows)
            pooled = math.sqrt(ss / (len(rows) - len(drops)))
            for d in drops:
                f.write(f"{obs},{d},{means[d]:.6g},{pooled / math.sqrt(seeds):.4g},"
                        f"LIGGGHTS {variant}\n")


def summaries_from_runs(out):
    """Writes <variant>.csv again from liggghts_runs/<variant>.csv (no run)."""
    for name in sorted(os.listdir(os.path.join(out, "liggghts_runs"))):
        variant = name[: -len(".csv")]
        rows = []
        with open(os.path.join(out, "liggghts_runs", name)) as f:
            next(f)
            for line in f:
                d, seed, mass, top = line.strip().split(",")
                rows.append((int(d), int(seed), {"mass_g": float(mass), "top_mm": float(top)}))
        write_summary(out, variant, rows, sorted({d for d, _, _ in rows}))


if __name__ == "__main__":
    main()
