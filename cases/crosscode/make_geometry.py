#!/usr/bin/python3
"""Writes the cross-code apparatus's meshes (ASCII STL, metres): the square plate
the heap forms on (80 mm, z = 0) and, for LIGGGHTS only, the plane below it
whose crossing deletes a sphere (400 mm square, z = -0.05 m)."""
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def square(name, half, z):
    a, b, c, d = (-half, -half), (half, -half), (half, half), (-half, half)
    lines = [f"solid {name}"]
    for tri in [(a, b, c), (a, c, d)]:
        lines += ["  facet normal 0 0 1", "    outer loop"]
        lines += [f"      vertex {x:.6f} {y:.6f} {z:.6f}" for x, y in tri]
        lines += ["    endloop", "  endfacet"]
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    with open(os.path.join(HERE, "geometry", "plate.stl"), "w") as f:
        f.write(square("plate", 0.04, 0.0))
    with open(os.path.join(HERE, "geometry", "delete_plane.stl"), "w") as f:
        f.write(square("delete_plane", 0.2, -0.05))
