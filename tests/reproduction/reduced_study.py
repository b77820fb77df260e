#!/usr/bin/env python3
"""The reduced reproduction of the paper's study that CI runs.

    /usr/bin/python3 tests/reproduction/reduced_study.py TALUS [WORK_DIR]

Runs configs/sweeps/ci_reduced.toml (a coarse square column at H = 1.25,
2.5 and 3.75 cm) through `talus sweep run` and `talus report`, and checks
the paper's robust qualitative findings with the margins they hold by here:

* R_n grows with alpha in each direction class (edge, vertex): from one
  height to the next by at least MIN_RN_STEP. Measured: edge 0.01, 0.50,
  1.01; vertex -0.005, 0.28, 0.49.
* The shortest column keeps its four-fold shape, with more grains towards
  the vertices: the share of grains whose angle lies within 22.5 degrees of
  a vertex direction (0.586 for a uniformly filled square; 0.5 for a
  circle) stays above MIN_VERTEX_SHARE. Measured: 0.627 at the release,
  0.618 at rest.

Exit status 0 when every check holds; the numbers are printed either way.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

MIN_RN_STEP = 0.15
MIN_VERTEX_SHARE = 0.56

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def vertex_share(histogram):
    share = 0.0
    for k, fraction in enumerate(histogram):
        centre = (k + 0.5) * 3.6
        if any(abs((centre - v + 180) % 360 - 180) <= 22.5 for v in (45, 135, 225, 315)):
            share += fraction
    return share


def main():
    talus = os.path.abspath(sys.argv[1])
    work = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="talus_reduced_study_")
    out = os.path.join(work, "sweep")
    env = dict(os.environ, OMP_PROC_BIND="false")
    sweep = os.path.join(REPO, "configs", "sweeps", "ci_reduced.toml")
    for command in ([talus, "sweep", "run", sweep, "--out", out, "--jobs", "2"],
                    [talus, "report", out, "--no-figures"]):
        done = subprocess.run(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if done.returncode != 0:
            print(done.stdout)
            print(f"reduced_study: FAILED: {' '.join(command)} exited {done.returncode}")
            return 1
    rows = list(csv.DictReader(open(os.path.join(out, "report", "runout_classes.csv"))))
    failures = []
    for kind in ("edge", "vertex"):
        series = sorted((float(r["alpha"]), float(r["Rn_mean"])) for r in rows if r["kind"] == kind)
        print(f"{kind:6s} alpha, Rn: " + ", ".join(f"({a:.3g}, {rn:.3f})" for a, rn in series))
        if len(series) != 3:
            failures.append(f"{kind}: {len(series)} heights in the report, 3 expected")
            continue
        for (a0, r0), (a1, r1) in zip(series, series[1:]):
            if r1 - r0 < MIN_RN_STEP:
                failures.append(f"{kind}: Rn grows by {r1 - r0:.3f} from alpha {a0:.3g} to {a1:.3g}, "
                                f"less than {MIN_RN_STEP}")
    shortest = min(os.listdir(os.path.join(out, "runs")), key=lambda i: float(i.split("_H")[1]))
    histogram = json.load(open(os.path.join(out, "runs", shortest, "runout.json")))["polar_histogram"]
    initial, final = vertex_share(histogram["initial"]), vertex_share(histogram["final"])
    print(f"{shortest}: share of grains within 22.5 degrees of a vertex: {initial:.3f} at the release, "
          f"{final:.3f} at rest")
    if final < MIN_VERTEX_SHARE:
        failures.append(f"{shortest}: vertex share {final:.3f} at rest, below {MIN_VERTEX_SHARE}")
    for f in failures:
        print("reduced_study: FAILED: " + f)
    if not failures:
        print("reduced_study: passed")
        if len(sys.argv) <= 2:
            shutil.rmtree(work)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
