#!/usr/bin/env python3
"""Statistical agreement of run-out between two ensembles of runs.

    bench/agreement/compare.py A_DIR B_DIR [--labels A B] [--png out.png]

A_DIR and B_DIR are outputs of ensemble.sh (seed_<k>/runout_directions.csv).
The same seeds give the same packings on both sides; the collapses differ
because a granular collapse is chaotic (roundoff differences between backends
grow), so agreement is judged on the ensemble: for each measured direction,
the means of R_inf differ by less than 2 combined standard errors
(|mean_A - mean_B| < 2 sqrt(se_A^2 + se_B^2)), and the same for the mean over
all directions. Prints a table; exit status 0 if every test passes, 1 if not.
"""
import argparse
import csv
import math
import pathlib
import sys


def load(directory):
    runs = {}
    for path in sorted(pathlib.Path(directory).glob("seed_*/runout_directions.csv")):
        seed = path.parent.name.split("_", 1)[1]
        with open(path) as f:
            rows = list(csv.DictReader(f))
        runs[seed] = {(float(r["theta_deg"]), r["kind"]): float(r["R_inf_m"]) for r in rows}
    if len(runs) < 2:
        sys.exit(f"compare.py: {directory} holds {len(runs)} analysed runs (seed_*/runout_directions.csv); need >= 2")
    return runs


def stats(values):
    n = len(values)
    mean = sum(values) / n
    var = sum((v - mean) ** 2 for v in values) / (n - 1)
    return mean, math.sqrt(var), math.sqrt(var / n)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--labels", nargs=2, default=["A", "B"])
    ap.add_argument("--png")
    args = ap.parse_args()
    a, b = load(args.a), load(args.b)
    directions = sorted(next(iter(a.values())).keys())
    rows, ok = [], True
    series = {"A": [], "B": []}
    for key in directions + [("mean", "all")]:
        if key == ("mean", "all"):
            va = [sum(r.values()) / len(r) for r in a.values()]
            vb = [sum(r.values()) / len(r) for r in b.values()]
        else:
            va = [r[key] for r in a.values()]
            vb = [r[key] for r in b.values()]
        ma, sa, ea = stats(va)
        mb, sb, eb = stats(vb)
        combined = math.sqrt(ea * ea + eb * eb)
        z = abs(ma - mb) / combined if combined > 0 else 0.0
        passed = z < 2
        ok &= passed
        rows.append((key, ma, sa, ea, mb, sb, eb, z, passed))
        if key != ("mean", "all"):
            series["A"].append((key[0], ma, ea))
            series["B"].append((key[0], mb, eb))
    la, lb = args.labels
    print(f"{len(a)} runs ({la}) against {len(b)} runs ({lb}); R_inf in cm, mean +- standard error (std)")
    print(f"{'theta':>6} {'kind':<8} {la:>22} {lb:>22} {'|diff|/se':>9}  pass")
    for key, ma, sa, ea, mb, sb, eb, z, passed in rows:
        theta = key[0] if isinstance(key[0], str) else f"{key[0]:.0f}"
        print(f"{theta:>6} {key[1]:<8} {100*ma:8.3f} +- {100*ea:5.3f} ({100*sa:5.3f})"
              f" {100*mb:8.3f} +- {100*eb:5.3f} ({100*sb:5.3f}) {z:9.2f}  {'yes' if passed else 'NO'}")
    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4))
        for tag, label, shift in (("A", la, -1.0), ("B", lb, 1.0)):
            th = [t + shift for t, _, _ in series[tag]]
            ax.errorbar(th, [100 * m for _, m, _ in series[tag]], yerr=[200 * e for _, _, e in series[tag]],
                        fmt="o", capsize=3, label=f"{label} (mean, 2 se)")
        ax.set_xlabel("direction theta (deg)")
        ax.set_ylabel("R_inf (cm)")
        ax.set_title("Run-out per direction: ensemble agreement")
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.png, dpi=120)
    print("agreement: " + ("every direction within 2 combined standard errors" if ok else "NOT within 2 se somewhere"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
