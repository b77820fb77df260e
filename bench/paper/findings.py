#!/usr/bin/env python3
"""The paper's stated findings, measured on a report (talus report's runout_classes.csv).

    /usr/bin/python3 bench/paper/findings.py REPORT_DIR

Prints, per cross-section and friction:
  * edge against vertex (and short against long edge) at equal alpha and at
    equal alpha_eff: the ratio of the classes' Rn, the edge curve
    interpolated (linearly in log alpha) at the other class's abscissae
    where they overlap;
  * the spread of Rn across mu_p at equal alpha_eff within a class
    (alpha_eff collapses mu_p when the spread is small next to the spread
    at equal alpha);
  * R-tilde's collapse of the classes of one cross-section: the scatter of
    log Rt about one smooth curve in alpha_eff, against that of log Rn.
"""
import csv
import math
import sys
from collections import defaultdict

import warnings

import numpy as np

warnings.simplefilter("ignore", np.RankWarning)


def interp_log(x_from, y_from, x_at):
    order = np.argsort(x_from)
    xf, yf = np.log(np.asarray(x_from)[order]), np.asarray(y_from)[order]
    out = []
    for x in x_at:
        lx = math.log(x)
        out.append(np.interp(lx, xf, yf) if xf[0] <= lx <= xf[-1] else math.nan)
    return np.array(out)


def scatter_about_curve(x, y):
    """RMS of log y about a quadratic in log x (points with y > 0)."""
    x, y = np.asarray(x), np.asarray(y)
    ok = (y > 0) & (x > 0)
    if ok.sum() < 4:
        return math.nan
    lx, ly = np.log(x[ok]), np.log(y[ok])
    coef = np.polyfit(lx, ly, 2)
    return float(np.sqrt(np.mean((ly - np.polyval(coef, lx)) ** 2)))


def main():
    rows = list(csv.DictReader(open(sys.argv[1].rstrip("/") + "/runout_classes.csv")))
    by = defaultdict(list)
    for r in rows:
        by[(r["shape"], float(r["mu_p"]), r["kind"])].append(r)
    shapes = sorted({k[0] for k in by})
    pairs = [("edge", "vertex"), ("short edge", "long edge"), ("short edge", "vertex"), ("long edge", "vertex")]
    for shape in shapes:
        print(f"== {shape}")
        mus = sorted({k[1] for k in by if k[0] == shape})
        for mu in mus:
            for a, b in pairs:
                ra, rb = by.get((shape, mu, a)), by.get((shape, mu, b))
                if not ra or not rb:
                    continue
                # At one mu_p, alpha_eff is alpha times a constant: equal alpha is equal alpha_eff.
                for axis in ("alpha",):
                    key = axis
                    xa = [float(r[key]) for r in ra]
                    ya = [float(r["Rn_mean"]) for r in ra]
                    xb = [float(r[key]) for r in rb]
                    yb = np.array([float(r["Rn_mean"]) for r in rb])
                    at = interp_log(xa, ya, xb)
                    ok = np.isfinite(at) & (yb > 0.05)
                    if ok.any():
                        ratio = at[ok] / yb[ok]
                        print(f"  mu_p {mu:g}: Rn({a}) / Rn({b}) at equal alpha (and alpha_eff): "
                              + ", ".join(f"{v:.2f}" for v in ratio) + f" (mean {ratio.mean():.2f}, {ok.sum()} points)")
        kinds = sorted({k[2] for k in by if k[0] == shape})
        for kind in kinds:
            cls = [r for k, v in by.items() if k[0] == shape and k[2] == kind for r in v]
            s_eff = scatter_about_curve([float(r["alpha_eff_mean"]) for r in cls], [float(r["Rn_mean"]) for r in cls])
            s_alpha = scatter_about_curve([float(r["alpha"]) for r in cls], [float(r["Rn_mean"]) for r in cls])
            print(f"  {kind}: scatter of log Rn over mu_p about one curve: {s_alpha:.3f} against alpha, "
                  f"{s_eff:.3f} against alpha_eff")
        cls = [r for k, v in by.items() if k[0] == shape for r in v]
        s_rt = scatter_about_curve([float(r["alpha_eff_mean"]) for r in cls], [float(r["Rt_mean"]) for r in cls])
        s_rn = scatter_about_curve([float(r["alpha_eff_mean"]) for r in cls], [float(r["Rn_mean"]) for r in cls])
        print(f"  all classes: scatter of log Rt about one curve in alpha_eff {s_rt:.3f}, of log Rn {s_rn:.3f}")


if __name__ == "__main__":
    main()
