#!/usr/bin/python3
"""Where the feed of angle-of-repose runs ended, from their particles.csv.

For each run folder: how many spheres are in the hopper (z above 300 mm), on the
pipe (z 195-300 mm within 60 mm of the axis) and elsewhere, and the top of the
spheres on the pipe in 5 mm rings from the axis (the shape of the deposit: a
cone falls steadily from the axis to the rim at 50 mm; a cake is flat).

  /usr/bin/python3 cases/aor/profile.py cases/aor/results/aor_2mm_12mN_stream2 ...
"""
import os
import sys

import numpy as np

PIPE_TOP = 0.200  # m, geometry/aor/pipe.stl
HOPPER_OUTLET = 0.300  # m: anything above is taken as still in the hopper
RING = 0.005  # m
RINGS = 12  # to 60 mm


def load(folder):
    path = os.path.join(folder, "particles.csv")
    if not os.path.exists(path):
        return None
    data = np.genfromtxt(path, delimiter=",", names=True, usecols=(0, 1, 2, 3))
    return data["x"], data["y"], data["z"], data["diameter"]


def report(folder):
    loaded = load(folder)
    if loaded is None:
        print(f"{folder}: no particles.csv (the run is not finished, or ran elsewhere)")
        return
    x, y, z, d = loaded
    r = np.hypot(x, y)
    in_hopper = z > HOPPER_OUTLET
    on_pipe = (z > PIPE_TOP - 0.005) & (z <= HOPPER_OUTLET) & (r < 0.060)
    print(f"{folder}: {len(z)} spheres; hopper {in_hopper.sum()}, pipe {on_pipe.sum()}, "
          f"elsewhere {len(z) - in_hopper.sum() - on_pipe.sum()}")
    tops = []
    for k in range(RINGS):
        ring = on_pipe & (r >= k * RING) & (r < (k + 1) * RING)
        tops.append(f"{1000 * (z[ring] + d[ring] / 2).max():.1f}" if ring.any() else "-")
    print("  ring (mm) " + " ".join(f"{5 * k:>5}" for k in range(RINGS)))
    print("  top (mm)  " + " ".join(f"{t:>5}" for t in tops))


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    for folder in sys.argv[1:]:
        report(folder)


if __name__ == "__main__":
    main()
