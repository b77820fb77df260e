#!/usr/bin/env python3
"""Plots of one run's run-out analysis (the runout.json written by `talus analyze`).

    python3 app/plots/plot_runout.py RUN_DIR/runout.json [--out RUN_DIR]

Writes, beside the JSON unless --out says otherwise:
  polar_histogram.png  fraction of grains per 3.6° sector, initial and final (the paper's Fig. 2a-d)
  fronts.png           front position R(theta, t) in each measured direction
  deposit_contour.png  height map of the final deposit with the initial cross-section
  runout_directions.png  R_inf, Rn and Rt per measured direction
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def polar_histogram(data, out):
    hist = data["polar_histogram"]
    bins = len(hist["final"])
    width = 2 * math.pi / bins
    # Bin k holds (k w, (k+1) w]: draw its bar centred on (k + 1/2) w.
    theta = (np.arange(bins) + 0.5) * width
    fig, axes = plt.subplots(1, 2, subplot_kw={"projection": "polar"}, figsize=(9, 4.5))
    for ax, key, title in ((axes[0], "initial", "initial"), (axes[1], "final", "final deposit")):
        ax.bar(theta, 100 * np.asarray(hist[key]), width=width, edgecolor="k", linewidth=0.3)
        ax.set_title(f"{title}: % of grains per {360 / bins:.1f}° sector")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "polar_histogram.png"), dpi=130)
    plt.close(fig)


def fronts(data, out):
    fr = data.get("fronts")
    if not fr or not fr["time"]:
        return
    t = np.asarray(fr["time"])
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for k, theta in enumerate(fr["theta_deg"]):
        ax.plot(t, 100 * np.asarray(fr["front"][k]), label=f"{theta:g}°")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("front distance from axis [cm]")
    ax.legend(title="direction", fontsize=8, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fronts.png"), dpi=130)
    plt.close(fig)


def deposit_contour(data, out):
    hm = data.get("height_map")
    if not hm or hm["nx"] == 0:
        return
    nx, ny, cell = hm["nx"], hm["ny"], hm["cell"]
    top = np.array([np.nan if v is None else v for v in hm["top"]], dtype=float).reshape(ny, nx)
    x = 100 * (hm["x0"] + (np.arange(nx) + 0.5) * cell)
    y = 100 * (hm["y0"] + (np.arange(ny) + 0.5) * cell)
    fig, ax = plt.subplots(figsize=(6, 5.2))
    cs = ax.contourf(x, y, np.ma.masked_invalid(100 * top), levels=12, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="deposit height [cm]")
    poly = data.get("cross_section", {}).get("vertices")
    if poly:
        p = 100 * np.asarray(poly + [poly[0]])
        ax.plot(p[:, 0], p[:, 1], "w--", lw=1.2, label="initial cross-section")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [cm]")
    ax.set_ylabel("y [cm]")
    ax.set_title("final deposit")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "deposit_contour.png"), dpi=130)
    plt.close(fig)


def directions(data, out):
    rows = data.get("directions", [])
    if not rows:
        return
    labels = [f"{r['theta_deg']:g}°\n{r.get('kind', '')}" for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    for ax, key, name in ((axes[0], "R_inf", "R_inf [cm]"), (axes[1], "Rn", "Rn = (R_inf - R_i) / R_i"),
                          (axes[2], "Rt", "Rt = (R_inf - R_i) / R_equiv")):
        vals = [r[key] if r[key] is not None else np.nan for r in rows]
        if key == "R_inf":
            vals = [100 * v for v in vals]
        ax.bar(range(len(rows)), vals, color="tab:blue")
        ax.set_xticks(range(len(rows)), labels, fontsize=7)
        ax.set_title(name)
        ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "runout_directions.png"), dpi=130)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runout_json")
    parser.add_argument("--out", default=None, help="folder for the PNG files (default: beside the JSON)")
    args = parser.parse_args(argv)
    try:
        with open(args.runout_json) as f:
            data = json.load(f)
    except (OSError, json.JSONDecodeError) as err:
        print(f"plot_runout: cannot read {args.runout_json}: {err}", file=sys.stderr)
        return 2
    out = args.out or os.path.dirname(os.path.abspath(args.runout_json))
    os.makedirs(out, exist_ok=True)
    polar_histogram(data, out)
    fronts(data, out)
    deposit_contour(data, out)
    directions(data, out)
    print(f"plots written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
