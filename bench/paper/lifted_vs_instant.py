#!/usr/bin/env python3
"""The run-out of a column released by lifting its tube against the same
column released at once: R_inf per measured direction of both runs (from
`talus analyze`'s runout.json), as a table and one polar figure.

  python3 bench/paper/lifted_vs_instant.py LIFTED_RUN INSTANT_RUN [--out FIGURE.png]

Each run directory must hold runout.json (talus analyze DIR writes it).
"""
import argparse
import json
import math
import os
import sys


def load(run):
    path = os.path.join(run, "runout.json")
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        sys.exit(f"lifted_vs_instant: cannot read {path} ({e.strerror}): run `talus analyze {run}` first")
    except json.JSONDecodeError as e:
        sys.exit(f"lifted_vs_instant: {path} is not valid JSON ({e}): run `talus analyze {run}` again")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("lifted")
    p.add_argument("instant")
    p.add_argument("--out", help="figure (PNG); default lifted_vs_instant.png in the lifted run's directory")
    a = p.parse_args()
    lifted, instant = load(a.lifted), load(a.instant)
    by_theta = {d["theta_deg"]: d for d in instant["directions"]}
    rows = []
    for d in lifted["directions"]:
        o = by_theta.get(d["theta_deg"])
        if o is None:
            sys.exit(f"lifted_vs_instant: direction {d['theta_deg']} deg of {a.lifted} is not measured in {a.instant}")
        rows.append((d["theta_deg"], d["kind"], d["R_inf"], o["R_inf"]))
    print(f"lifted: {a.lifted} (complete: {lifted['complete']}, t = {lifted['final_time']:.3f} s)")
    print(f"instant: {a.instant} (complete: {instant['complete']}, t = {instant['final_time']:.3f} s)")
    print("| theta | direction | R_inf lifted (cm) | R_inf instant (cm) | lifted / instant |")
    print("|---|---|---|---|---|")
    for theta, kind, rl, ri in rows:
        print(f"| {theta} | {kind} | {100 * rl:.2f} | {100 * ri:.2f} | {rl / ri:.3f} |")
    for kind in sorted({r[1] for r in rows}):
        ls = [r[2] for r in rows if r[1] == kind]
        its = [r[3] for r in rows if r[1] == kind]
        print(f"mean {kind}: lifted {100 * sum(ls) / len(ls):.2f} cm, instant {100 * sum(its) / len(its):.2f} cm, "
              f"ratio {sum(ls) / sum(its):.3f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(5.5, 5.5))
    ax = fig.add_subplot(projection="polar")
    thetas = [math.radians(r[0]) for r in rows] + [math.radians(rows[0][0])]
    for k, label, style in ((2, "lifted tube", "o-"), (3, "instant release", "s--")):
        radii = [100 * r[k] for r in rows] + [100 * rows[0][k]]
        ax.plot(thetas, radii, style, label=label)
    ax.set_title(f"R_inf (cm) per direction, H = {100 * lifted['height']:.1f} cm")
    ax.legend(loc="lower left", bbox_to_anchor=(-0.1, -0.12))
    out = a.out or os.path.join(a.lifted, "lifted_vs_instant.png")
    fig.savefig(out, dpi=120, bbox_inches="tight")
    print(f"figure: {out}")


if __name__ == "__main__":
    main()
