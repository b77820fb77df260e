#!/usr/bin/env python3
"""A talus scene of the LAMMPS bed's spheres where a LAMMPS dump left them, for
timing the two codes on the same positions (bench/README.md, "Spheres against
LAMMPS, side by side").

    /usr/bin/python3 bench/lammps/bed_from_dump.py DUMP OUT.toml

DUMP: a LAMMPS text dump with columns `id x y z radius` (its last snapshot
is taken; in.time writes one after its timed run). The scene: the dump's box, periodic in x and y, a
frictional base at z = 0, the spheres at rest at the dump's positions, and
the contact parameters of in.bed (Kn = 1e5 N/m, Kt = 2/7 Kn, e = 0.2 between
spheres, mu = 0.4, rho = 2650 kg/m^3), dt = 0.05 sqrt(m / Kn) as in.bed's.
"""
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    lines = open(sys.argv[1]).read().splitlines()
    last = max(i for i, l in enumerate(lines) if l.startswith("ITEM: TIMESTEP"))
    lines = lines[last:]  # the dump's last snapshot
    box = [list(map(float, lines[i].split()[:2])) for i in range(5, 8)]
    header = lines[8].split()[2:]
    col = {name: k for k, name in enumerate(header)}
    rows = [l.split() for l in lines[9:] if l.strip()]
    # talus refuses a grain that starts inside a wall: the lowest spheres rest
    # a few 1e-8 m into the base, so the bed is lifted by that (its contacts
    # with the base form again in the warm-up).
    lift = max(0.0, max(float(r[col["radius"]]) - float(r[col["z"]]) for r in rows)) + 1e-12
    out = [f"# {len(rows)} spheres of {sys.argv[1]} (bench/lammps/bed_from_dump.py)",
           "[simulation]", 'dt = "auto"', "safety_factor = 0.05", 'end = "duration"', "duration = 0.01",
           "[domain]", f"lo = [{box[0][0]!r}, {box[1][0]!r}, {box[2][0]!r}]",
           f"hi = [{box[0][1]!r}, {box[1][1]!r}, {box[2][1]!r}]", 'periodic = ["x", "y"]',
           "[[materials]]", 'name = "grain"', "density = 2650.0", "normal_stiffness = 1.0e5",
           "tangential_stiffness = 28571.42857142857", "restitution = 0.2", "friction = 0.4",
           "[[walls]]", 'name = "base"', "point = [0.0, 0.0, 0.0]", "normal = [0.0, 0.0, 1.0]", 'material = "grain"',
           "[output]", "frame_interval = 0.01", 'fields = ["position"]', 'surfaces = "none"']
    for r in rows:
        x, y, z, radius = (float(r[col[c]]) for c in ("x", "y", "z", "radius"))
        z += lift
        x %= box[0][1] - box[0][0]
        y %= box[1][1] - box[1][0]
        out += ["[[grains]]", 'shape = "sphere"', f"radius = {radius!r}", f"position = [{x!r}, {y!r}, {z!r}]",
                'material = "grain"']
    open(sys.argv[2], "w").write("\n".join(out) + "\n")
    print(f"wrote {sys.argv[2]}: {len(rows)} spheres, lifted {lift:.3g} m off the base")


if __name__ == "__main__":
    main()
