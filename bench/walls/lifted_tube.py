#!/usr/bin/env python3
"""The lifted tube against the instant release: runs
configs/examples/lifted_tube.toml as written and without its tube (the
instant release of the paper's simulations), for seeds 1..N of the packing,
analyses every run and plots the run-out R_inf per direction (mean over the
seeds, with their spread), and prints the mean over directions per seed, so
that the difference is read against the run-to-run scatter.

    python3 bench/walls/lifted_tube.py --talus build/openmp/app/talus --out runs/lifted_tube --seeds 3

Writes OUT/lifted_vs_instant.png and .svg and OUT/lifted_vs_instant.csv.
Extra --set overrides (e.g. walls.tube.velocity=0,0,0.2) go to every run
after `--`.
"""
import argparse
import csv
import math
import os
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENE = ROOT / "configs" / "examples" / "lifted_tube.toml"


def without_table(text, name):
    """The scene text without the [[walls]] table whose name is `name`."""
    blocks = re.split(r"(?m)^(?=\[)", text)
    kept = [b for b in blocks
            if not (b.startswith("[[walls]]") and re.search(r'(?m)^name\s*=\s*"' + re.escape(name) + '"', b))]
    if len(kept) != len(blocks) - 1:
        sys.exit(f"{SCENE}: no single [[walls]] table named {name!r}")
    return "".join(kept)


def run(talus, scene, out, sets):
    cmd = [talus, "run", str(scene), "--out", str(out), "--force"]
    for s in sets:
        cmd += ["--set", s]
    print("$", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    subprocess.run([talus, "analyze", str(out)], check=True, stdout=subprocess.DEVNULL)
    with open(out / "runout_directions.csv") as f:
        return {float(r["theta_deg"]): float(r["R_inf_m"]) for r in csv.DictReader(f)}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--talus", default=str(ROOT / "build" / "openmp" / "app" / "talus"))
    p.add_argument("--out", default="runs/lifted_tube", type=pathlib.Path)
    p.add_argument("--seeds", type=int, default=1, help="packings 1..N (simulation.seed)")
    p.add_argument("sets", nargs="*", help="--set overrides for every run (after --)")
    a = p.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    instant_scene = a.out / "instant_release.toml"
    instant_scene.write_text(f"# {SCENE.name} without its tube (written by bench/walls/lifted_tube.py)\n" +
                             without_table(SCENE.read_text(), "tube"))
    runs = {"lifted": [], "instant": []}
    for seed in range(1, a.seeds + 1):
        sets = a.sets + [f"simulation.seed={seed}"]
        runs["lifted"].append(run(a.talus, SCENE, a.out / f"lifted_seed{seed}", sets))
        runs["instant"].append(run(a.talus, instant_scene, a.out / f"instant_seed{seed}", sets))
    thetas = sorted(runs["lifted"][0])

    def mean(xs):
        return sum(xs) / len(xs)

    def spread(xs):
        m = mean(xs)
        return math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else 0.0

    per_dir = {k: {t: [r[t] for r in v] for t in thetas} for k, v in runs.items()}
    with open(a.out / "lifted_vs_instant.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["theta_deg", "R_inf_lifted_mean_m", "R_inf_lifted_std_m", "R_inf_instant_mean_m",
                    "R_inf_instant_std_m", "seeds"])
        for t in thetas:
            w.writerow([t, mean(per_dir["lifted"][t]), spread(per_dir["lifted"][t]), mean(per_dir["instant"][t]),
                        spread(per_dir["instant"][t]), a.seeds])
    print(f"{'theta':>6} {'lifted':>16} {'instant':>16}   (R_inf, m: mean +- std over {a.seeds} seeds)")
    for t in thetas:
        print(f"{t:6.1f} {mean(per_dir['lifted'][t]):8.4f} +- {spread(per_dir['lifted'][t]):5.4f}"
              f" {mean(per_dir['instant'][t]):8.4f} +- {spread(per_dir['instant'][t]):5.4f}")
    overall = {k: [mean(list(r.values())) for r in v] for k, v in runs.items()}
    for k in ("lifted", "instant"):
        print(f"{k:>8}: mean over directions per seed " + " ".join(f"{x:.4f}" for x in overall[k]) +
              f"; mean {mean(overall[k]):.4f} +- {spread(overall[k]):.4f} m")
    print(f"lifted / instant: {mean(overall['lifted']) / mean(overall['instant']):.3f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(5, 5))
    ax = fig.add_subplot(projection="polar")
    closed = thetas + thetas[:1]
    for key, label, style in (("lifted", "tube lifted", "o-"), ("instant", "instant release", "s--")):
        m = [mean(per_dir[key][t]) * 100 for t in closed]
        e = [spread(per_dir[key][t]) * 100 for t in closed]
        line, = ax.plot([math.radians(t) for t in closed], m, style, label=label)
        ax.fill_between([math.radians(t) for t in closed], [x - y for x, y in zip(m, e)],
                        [x + y for x, y in zip(m, e)], color=line.get_color(), alpha=0.2)
    ax.set_title(f"R_inf per direction (cm), mean and std of {a.seeds} seeds")
    ax.legend(loc="lower right", fontsize=8)
    for ext in ("png", "svg"):
        fig.savefig(a.out / f"lifted_vs_instant.{ext}", dpi=120, bbox_inches="tight")
    print("written:", a.out / "lifted_vs_instant.png")


if __name__ == "__main__":
    main()
