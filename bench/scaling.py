#!/usr/bin/python3
"""Time per step and memory per grain against grain count, for sphero-polyhedra
and spheres, with `talus bench` (from each scene's start: a fresh column of
Voronoi cells, a bed of spheres on its lattice).

  /usr/bin/python3 bench/scaling.py run [--family polyhedra,spheres] [--max-grains N] [--talus BIN]
        [--threads T] [--out DIR] [--steps S]
  /usr/bin/python3 bench/scaling.py plot DIR        # DIR/scaling.png and a table on standard output

Polyhedra: the paper's square column (configs/bench/column_H10cm.toml, side
5 cm, d = 2 mm) at heights that give about 1e3, 3e3, 1e4, 2.5e4, 6e4, 1.25e5
grains. Spheres: configs/bench/sphere_bed_1e4.toml with count 1e3 to 1e6 (28
layers deep where the count allows). Sizes above --max-grains, or whose run
the machine's memory refuses, are skipped (and said to be). The growth must
be linear in N: the plot shows time per step per grain, which is flat then.
"""
import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

TOP = Path(__file__).resolve().parents[1]

# grains -> the overrides that give them (about)
POLYHEDRA = {n: [f"generators.column.height={h}"] for n, h in
             ((1000, 0.004), (3000, 0.012), (10000, 0.04), (25000, 0.10), (60000, 0.24), (125000, 0.50))}
SPHERES = {n: [f"generators.bed.count={n}", f"generators.bed.across={a}"] for n, a in
           ((1000, 6), (10000, 19), (100000, 60), (1000000, 189))}
SCENES = {"polyhedra": (TOP / "configs/bench/column_H10cm.toml", POLYHEDRA),
          "spheres": (TOP / "configs/bench/sphere_bed_1e4.toml", SPHERES)}


def cmd_run(a):
    talus = a.talus or str(TOP / "build/openmp/app/talus")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for family in a.family.split(","):
        if family not in SCENES:
            sys.exit(f"scaling.py: unknown family {family} (polyhedra, spheres)")
        scene, sizes = SCENES[family]
        for n, sets in sizes.items():
            if n > a.max_grains:
                print(f"{family} {n}: skipped (above --max-grains {a.max_grains})", flush=True)
                continue
            json_path = out / f"{family}_{n}.json"
            if json_path.exists():
                print(f"{family} {n}: measured already ({json_path})", flush=True)
                continue
            command = [talus, "bench", str(scene), "--warmup", str(a.warmup), "--steps", str(a.steps),
                       "--profile-steps", "0", "--json", str(json_path)]
            for s in sets:
                command += ["--set", s]
            if a.threads:
                command += ["--threads", str(a.threads)]
            r = subprocess.run(command, capture_output=True, text=True, env=dict(os.environ, OMP_PROC_BIND="false"))
            if r.returncode != 0:
                print(f"{family} {n}: not measured (talus bench exit {r.returncode}): "
                      f"{r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ''}", flush=True)
                continue
            d = json.loads(json_path.read_text())
            print(f"{family} {d['grains']}: {d['seconds_per_step'] * 1e3:.3f} ms per step, "
                  f"{d['particle_steps_per_second']:.3g} particle-steps/s, "
                  f"{d['device_bytes_per_grain'] / 1024:.1f} KiB per grain on the device", flush=True)


def cmd_plot(a):
    out = Path(a.dir)
    rows = {}
    for p in sorted(out.glob("*_*.json")):
        d = json.loads(p.read_text())
        rows.setdefault("polyhedra" if d["physics"].startswith("polyhedra") else "spheres", []).append(d)
    if not rows:
        sys.exit(f"scaling.py: no talus bench results in {out}")
    print("| family | grains | touching partners per grain | ms per step | us per grain-step | "
          "device KiB per grain | host KiB per grain | device |")
    print("|---|---|---|---|---|---|---|---|")
    for family, ds in rows.items():
        ds.sort(key=lambda d: d["grains"])
        for d in ds:
            print(f"| {family} | {d['grains']} | {d['touching_partners_per_grain']:.2f} | "
                  f"{d['seconds_per_step'] * 1e3:.3f} | "
                  f"{d['seconds_per_step'] / d['grains'] * 1e6:.3f} | {d['device_bytes_per_grain'] / 1024:.1f} | "
                  f"{d['host_bytes_per_grain'] / 1024:.1f} | {d['device']} ({d['backend']}, {d['threads']}) |")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("no matplotlib: the table only (the plot needs Debian's python3-matplotlib)")
        return
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    for family, ds in rows.items():
        n = [d["grains"] for d in ds]
        left.plot(n, [d["seconds_per_step"] / d["grains"] * 1e6 for d in ds], "o-", label=family)
        right.plot(n, [d["device_bytes_per_grain"] / 1024 for d in ds], "o-", label=f"{family}, device")
        right.plot(n, [d["host_bytes_per_grain"] / 1024 for d in ds], "s--", label=f"{family}, host peak")
    for ax in (left, right):
        ax.set_xscale("log")
        ax.set_xlabel("grains")
        ax.legend(fontsize=8)
    left.set_yscale("log")
    left.set_ylabel("time per step per grain (us)")
    right.set_ylabel("memory per grain (KiB)")
    first = next(iter(rows.values()))[0]
    fig.suptitle(f"talus bench, {first['device']} ({first['backend']}, {first['threads']} threads), "
                 f"commit {first['commit']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "scaling.png", dpi=130)
    print(f"wrote {out / 'scaling.png'}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--family", default="polyhedra,spheres")
    r.add_argument("--max-grains", type=int, default=10 ** 7)
    r.add_argument("--talus")
    r.add_argument("--threads", type=int, default=0)
    r.add_argument("--out", default="runs/scaling")
    r.add_argument("--warmup", type=int, default=20)
    r.add_argument("--steps", type=int, default=200)
    r.set_defaults(func=cmd_run)
    pl = sub.add_parser("plot")
    pl.add_argument("dir")
    pl.set_defaults(func=cmd_plot)
    a = p.parse_args()
    a.func(a)


if __name__ == "__main__":
    main()
