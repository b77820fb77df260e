#!/usr/bin/env python3
"""Tests of app/plots/report.py, the study report of many runs.

    /usr/bin/python3 tests/report/test_report.py        (exit status non-zero on a failure)

Synthetic runout.json files are built for a study whose numbers obey a known finite-size scaling:
    Rt = (R_i/d)^(-beta1/nu) F[(alpha_eff - ALPHA_C_TRUE) (R_i/d)^(1/nu)],
    F(A) = 0.25 + 0.9 softplus(A)^0.6 (smooth, monotone),
with the paper's nu = 1.39 and beta1 = 0.28, the four cross-sections of the paper and three grain
sizes, so that R_i/d spans 1.7 to 27.5, and a 3 % log-normal scatter per direction (fixed seed).
The report must find alpha_c_inf within FIT_TOLERANCE of the truth with an interval that covers it.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SCRIPT = os.path.join(REPO, "app", "plots", "report.py")
PYTHON = sys.executable or "/usr/bin/python3"

NU, BETA1 = 1.39, 0.28
ALPHA_C_TRUE = 0.7
FIT_TOLERANCE = 0.1       # |fitted - true| alpha_c_inf
NOISE = 0.03              # log-normal scatter of Rt per direction
MU_W = 0.4


def F(A):
    return 0.25 + 0.9 * np.log1p(np.exp(A)) ** 0.6


def cross_section(shape):
    """(description, vertices, directions [(theta_deg, kind, R_i)])."""
    if shape == "square":
        h = 0.025
        verts = [[-h, -h], [h, -h], [h, h], [-h, h]]
        dirs = [(t, "edge" if t % 90 == 0 else "vertex", h if t % 90 == 0 else h * math.sqrt(2))
                for t in range(0, 360, 45)]
        return "square (4 vertices, area 0.0025 m^2)", verts, dirs
    if shape == "triangle":
        s = 0.06
        rc, ri = s / math.sqrt(3), s / (2 * math.sqrt(3))
        verts = [[rc * math.cos(math.radians(a)), rc * math.sin(math.radians(a))] for a in (90, 210, 330)]
        dirs = [(t, "vertex" if t in (90, 210, 330) else "edge", rc if t in (90, 210, 330) else ri)
                for t in (30, 90, 150, 210, 270, 330)]
        return "triangle (3 vertices, area 0.00155885 m^2)", verts, dirs
    L, W = {"rect6x3": (0.06, 0.03), "rect8x2": (0.08, 0.02)}[shape]
    a, b = L / 2, W / 2
    verts = [[-a, -b], [a, -b], [a, b], [-a, b]]
    tv = math.degrees(math.atan2(b, a))
    rv = math.hypot(a, b)
    dirs = [(0.0, "long edge", a), (tv, "vertex", rv), (90.0, "short edge", b), (180 - tv, "vertex", rv),
            (180.0, "long edge", a), (180 + tv, "vertex", rv), (270.0, "short edge", b), (360 - tv, "vertex", rv)]
    return f"rectangle (4 vertices, area {L * W:g} m^2)", verts, dirs


def make_run(run_dir, shape, d, mu_p, H, rng, complete=True, optional=True):
    """Writes run_dir/runout.json; returns its dict."""
    desc, verts, dirs = cross_section(shape)
    area = abs(0.5 * sum(verts[i][0] * verts[i - 1][1] - verts[i - 1][0] * verts[i][1] for i in range(len(verts))))
    r_eq = math.sqrt(area / math.pi)
    rows = []
    for theta, kind, r_i in dirs:
        size = r_i / d
        alpha = H / r_i
        ae = alpha / math.sqrt(MU_W + 2 * mu_p)
        A = (ae - ALPHA_C_TRUE) * size ** (1 / NU)
        rt = size ** (-BETA1 / NU) * F(A) * math.exp(NOISE * rng.standard_normal())
        r_inf = r_i + rt * r_eq
        row = {"theta_deg": theta, "kind": kind, "R_i": r_i, "R_inf": r_inf, "alpha": alpha, "alpha_eff": ae,
               "Rn": (r_inf - r_i) / r_i, "Rt": rt, "fss_y": rt * size ** (BETA1 / NU), "fss_x": None}
        if optional:
            row["R_inf_sector"] = r_inf * (1 + 0.02 * rng.standard_normal())
            row["R_inf_link"] = {"1.05": r_inf * 0.99, "1.5": r_inf * 1.02}
        rows.append(row)
    n = 100
    ang = (np.arange(n) + 0.5) * 2 * math.pi / n
    init = 1 + 0.5 * np.cos(4 * ang) ** 2
    final = 1 + 0.3 * np.sin(4 * ang) ** 2
    times = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25]
    front = [[r["R_i"] + (r["R_inf"] - r["R_i"]) * min(1.0, t / 0.2) for t in times] for r in rows]
    nx = ny = 8
    cell = 0.02
    top = []
    for j in range(ny):
        for i in range(nx):
            x, y = -0.08 + (i + 0.5) * cell, -0.08 + (j + 0.5) * cell
            rr = math.hypot(x, y)
            top.append(None if rr > 0.08 else H * 0.3 * (1 - rr / 0.08) + 0.002)
    data = {
        "run": os.path.join(run_dir, "run.h5"), "complete": complete, "final_time": 0.3,
        "cross_section": {"description": desc, "area": area, "R_equiv": r_eq, "vertices": verts},
        "height": H, "grain_size": d, "mu_w": MU_W, "mu_p": mu_p,
        "rule": {"link_factor": 1.2, "runout": "synthetic"}, "grains": 1000, "excluded_from_deposit": 3,
        "directions": rows,
        "polar_histogram": {"initial": list(init / init.sum()), "final": list(final / final.sum())},
        "fronts": {"time": times, "theta_deg": [r["theta_deg"] for r in rows], "front": front},
        "height_map": {"x0": -0.08, "y0": -0.08, "cell": cell, "nx": nx, "ny": ny, "top": top},
    }
    if optional:
        data["fronts"]["front_sector"] = [[v * 1.01 for v in f] for f in front]
        data["polar_histogram"]["frames"] = {
            "time": times, "histograms": [list((init * (1 - t / 0.25) + final * t / 0.25) /
                                               (init * (1 - t / 0.25) + final * t / 0.25).sum()) for t in times]}
    os.makedirs(run_dir, exist_ok=True)
    with open(os.path.join(run_dir, "runout.json"), "w") as f:
        json.dump(data, f)
    return data


SHAPES = ["square", "triangle", "rect6x3", "rect8x2"]
GRAIN_SIZES = [0.006, 0.003, 0.0015]
MUS = [0.2, 0.4]
HEIGHTS = [0.01, 0.02, 0.04, 0.08]
SEED_GROUP = ("square", 0.003, 0.4, 0.04)   # this run has a second seed


def make_study(root, seed=20240601):
    """The synthetic study; returns (runs_tsv path, {id: data}, [(id, series, overrides)])."""
    rng = np.random.default_rng(seed)
    runs, table = {}, []
    for shape in SHAPES:
        for d in GRAIN_SIZES:
            for mu in MUS:
                for H in HEIGHTS:
                    seeds = [1, 2] if (shape, d, mu, H) == SEED_GROUP else [1]
                    for seed in seeds:
                        rid = f"{shape}_d{d:g}_mu{mu:g}_H{H:g}_s{seed}"
                        # Half the runs lack the optional fields (R_inf_sector, R_inf_link, front_sector, frames).
                        optional = (d != 0.006)
                        runs[rid] = make_run(os.path.join(root, "runs", rid), shape, d, mu, H, rng, optional=optional)
                        ov = (f"generators.column.cell_size={d:g} materials.grain.friction={mu:g} "
                              f"generators.column.height={H:g} simulation.seed={seed}")
                        table.append((rid, shape, ov))
    tsv = os.path.join(root, "runs.tsv")
    with open(tsv, "w") as f:
        f.write("id\tseries\trun_dir\toverrides\n")
        for rid, series, ov in table:
            f.write(f"{rid}\t{series}\truns/{rid}\t{ov}\n")   # relative to the table's folder
    return tsv, runs, table


def run_report(*args):
    return subprocess.run([PYTHON, SCRIPT, *args], capture_output=True, text=True, timeout=600)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class ReportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="talus_report_test_")
        cls.tsv, cls.runs, cls.table = make_study(cls.tmp)
        cls.out = os.path.join(cls.tmp, "report")
        cls.proc = run_report(cls.tsv, "--out", cls.out, "--bootstrap", "30")
        if cls.proc.returncode != 0:
            raise AssertionError(f"report.py failed ({cls.proc.returncode}):\n{cls.proc.stdout}\n{cls.proc.stderr}")
        with open(os.path.join(cls.out, "fss.json")) as f:
            cls.fss = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_fss_fit_recovers_alpha_c_inf(self):
        fss = self.fss
        self.assertTrue(fss["fitted"])
        self.assertEqual(fss["nu"], NU)
        self.assertEqual(fss["beta1"], BETA1)
        a, unc = fss["alpha_c_inf"], fss["uncertainty"]
        lo, hi = fss["interval"]
        print(f"\n  fitted alpha_c_inf = {a:.4f} +- {unc:.3f} (interval {lo:.4f} .. {hi:.4f}; "
              f"true {ALPHA_C_TRUE})", file=sys.stderr)
        self.assertLess(abs(a - ALPHA_C_TRUE), FIT_TOLERANCE)
        self.assertLessEqual(lo, ALPHA_C_TRUE)
        self.assertGreaterEqual(hi, ALPHA_C_TRUE)
        self.assertLessEqual(abs(a - ALPHA_C_TRUE), unc)
        self.assertGreater(unc, 0)
        self.assertLess(unc, 0.5)     # informative, not the whole scan range
        n_classes = sum(len({r["kind"] for r in d["directions"]}) for d in self.runs.values())
        self.assertEqual(fss["n_points"], n_classes)
        self.assertIsNotNone(fss["scatter_min"])
        # The scatter at the optimum is about the injected noise (ln y residuals of about NOISE / sqrt(n)).
        self.assertLess(fss["scatter_min"], 0.01)
        self.assertTrue(fss["curve"]["A"] and len(fss["curve"]["A"]) == len(fss["curve"]["F"]))
        # The fitted curve follows the true F.
        A = np.array(fss["curve"]["A"])
        Fc = np.array(fss["curve"]["F"])
        inner = (A > np.percentile(A, 5)) & (A < np.percentile(A, 95))
        rel = np.abs(Fc[inner] / F(A[inner]) - 1)
        self.assertLess(float(np.median(rel)), 0.05)

    def test_directions_csv(self):
        rows = read_csv(os.path.join(self.out, "runout_directions.csv"))
        self.assertEqual(len(rows), sum(len(d["directions"]) for d in self.runs.values()))
        for col in ("id", "series", "cross_section", "mu_p", "mu_w", "H", "d", "seed", "theta_deg", "kind", "R_i",
                    "R_inf", "alpha", "alpha_eff", "Rn", "Rt", "fss_y", "fss_x", "R_inf_sector",
                    "R_inf_link_1.05", "R_inf_link_1.5", "complete"):
            self.assertIn(col, rows[0])
        a = self.fss["alpha_c_inf"]
        by_id = {}
        for r in rows:
            by_id.setdefault(r["id"], []).append(r)
        self.assertEqual(set(by_id), set(self.runs))
        for rid, data in self.runs.items():
            got = by_id[rid]
            self.assertEqual(len(got), len(data["directions"]))
            for r, k in zip(got, data["directions"]):
                self.assertAlmostEqual(float(r["theta_deg"]), k["theta_deg"], places=6)
                self.assertEqual(r["kind"], k["kind"])
                for q in ("R_i", "R_inf", "alpha", "alpha_eff", "Rn", "Rt", "fss_y"):
                    self.assertAlmostEqual(float(r[q]) / k[q], 1.0, places=8, msg=f"{rid} {q}")
                size = k["R_i"] / data["grain_size"]
                self.assertAlmostEqual(float(r["fss_x"]), (k["alpha_eff"] - a) * size ** (1 / NU), places=6)
                self.assertAlmostEqual(float(r["H"]), data["height"])
                self.assertAlmostEqual(float(r["d"]), data["grain_size"])
                self.assertAlmostEqual(float(r["mu_p"]), data["mu_p"])
                self.assertEqual(r["complete"], "true")
                if "R_inf_sector" in k:
                    self.assertAlmostEqual(float(r["R_inf_sector"]), k["R_inf_sector"], places=9)
                    self.assertAlmostEqual(float(r["R_inf_link_1.5"]), k["R_inf_link"]["1.5"], places=9)
                    self.assertAlmostEqual(float(r["R_inf_link_1.05"]), k["R_inf_link"]["1.05"], places=9)
                else:
                    self.assertEqual(r["R_inf_sector"], "")
                    self.assertEqual(r["R_inf_link_1.5"], "")
            self.assertEqual(got[0]["seed"], rid.rsplit("_s", 1)[1])
            self.assertEqual(got[0]["cross_section"], "rectangle" if rid.startswith("rect") else rid.split("_")[0])
            self.assertEqual(got[0]["shape"], rid.split("_")[0])

    def test_classes_two_seeds(self):
        rows = read_csv(os.path.join(self.out, "runout_classes.csv"))
        shape, d, mu, H = SEED_GROUP
        ids = [f"{shape}_d{d:g}_mu{mu:g}_H{H:g}_s{s}" for s in (1, 2)]
        # One class row per (run group, kind): the group of two seeds counts once.
        n_expected = sum(len({k["kind"] for k in data["directions"]}) for rid, data in self.runs.items()
                         if rid != ids[1])
        self.assertEqual(len(rows), n_expected)
        mine = [r for r in rows if r["ids"] == " ".join(ids)]
        self.assertEqual(sorted(r["kind"] for r in mine), ["edge", "vertex"])
        for r in mine:
            ks = [k for rid in ids for k in self.runs[rid]["directions"] if k["kind"] == r["kind"]]
            self.assertEqual(len(ks), 8)
            self.assertEqual(int(r["n_seeds"]), 2)
            self.assertEqual(int(r["n_directions"]), 4)
            self.assertEqual(int(r["n_values"]), 8)
            self.assertEqual(r["seeds"], "1 2")
            self.assertEqual(r["series"], shape)
            self.assertAlmostEqual(float(r["mu_p"]), mu)
            self.assertAlmostEqual(float(r["H"]), H)
            for q in ("R_inf", "Rn", "Rt", "alpha_eff"):
                v = np.array([k[q] for k in ks])
                self.assertAlmostEqual(float(r[q + "_mean"]), float(v.mean()), places=9, msg=q)
                self.assertAlmostEqual(float(r[q + "_std"]), float(v.std(ddof=1)), places=9, msg=q)
            sec = np.mean([abs(k["R_inf_sector"] - k["R_inf"]) / k["R_inf"] for k in ks])
            link = np.mean([abs(k["R_inf_link"]["1.5"] - k["R_inf_link"]["1.05"]) / k["R_inf"] for k in ks])
            self.assertAlmostEqual(float(r["sector_rel_diff_mean"]), sec, places=9)
            self.assertAlmostEqual(float(r["link_rel_diff_mean"]), link, places=9)
            self.assertAlmostEqual(float(r["alpha_eff_std"]), 0.0, places=9)
        # A single-seed class has no standard deviation of its seeds but one of its equivalent directions.
        single = [r for r in rows if r["ids"] == "triangle_d0.006_mu0.2_H0.02_s1"]
        self.assertEqual(len(single), 2)
        for r in single:
            ks = [k for k in self.runs[r["ids"]]["directions"] if k["kind"] == r["kind"]]
            self.assertEqual(int(r["n_directions"]), 3)
            self.assertAlmostEqual(float(r["Rt_std"]), float(np.std([k["Rt"] for k in ks], ddof=1)), places=9)
            self.assertEqual(r["sector_rel_diff_mean"], "")    # the optional fields are absent there

    def test_figures_written(self):
        stems = ["fig2_square", "fig3_triangle", "fig4_rect6x3", "fig5_rect8x2", "fig6_fronts", "fig7_polar_time",
                 "fig8_deposits", "fig9_rtilde", "fig10_fss"]
        for stem in stems:
            for ext in ("png", "svg"):
                path = os.path.join(self.out, f"{stem}.{ext}")
                self.assertTrue(os.path.isfile(path), path)
                self.assertGreater(os.path.getsize(path), 1000, path)
        with open(os.path.join(self.out, "fig2_square.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertFalse([n for n in os.listdir(self.out) if n.endswith(".part")])
        with open(os.path.join(self.out, "report.json")) as f:
            rep = json.load(f)
        self.assertEqual(rep["runs_used"], len(self.runs))
        self.assertEqual(rep["runs_listed"], len(self.runs))
        self.assertEqual(rep["cross_sections"], {s: len([r for r in self.runs if r.startswith(s)]) for s in SHAPES})
        for stem in stems:
            self.assertIn(stem + ".png", rep["files"])
        for name in ("runout_directions.csv", "runout_classes.csv", "fss.json", "report.json"):
            self.assertIn(name, rep["files"])
            self.assertTrue(os.path.isfile(os.path.join(self.out, name)))
        self.assertIn("alpha_c_inf fitted", self.proc.stdout)
        self.assertIn("Rn range", self.proc.stdout)

    def test_given_alpha_c_inf(self):
        out = os.path.join(self.tmp, "given")
        p = run_report(self.tsv, "--out", out, "--alpha-c-inf", "0.5", "--no-figures")
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(out, "fss.json")) as f:
            fss = json.load(f)
        self.assertFalse(fss["fitted"])
        self.assertEqual(fss["alpha_c_inf"], 0.5)
        self.assertIsNone(fss["uncertainty"])
        rows = read_csv(os.path.join(out, "runout_directions.csv"))
        r = rows[0]
        size = float(r["R_i"]) / float(r["d"])
        self.assertAlmostEqual(float(r["fss_x"]), (float(r["alpha_eff"]) - 0.5) * size ** (1 / NU), places=6)
        self.assertFalse([n for n in os.listdir(out) if n.endswith(".png")])

    def test_incomplete_run_left_out(self):
        root = os.path.join(self.tmp, "incomplete")
        rng = np.random.default_rng(1)
        make_run(os.path.join(root, "a"), "square", 0.003, 0.2, 0.02, rng)
        make_run(os.path.join(root, "b"), "square", 0.003, 0.2, 0.04, rng, complete=False)
        tsv = os.path.join(root, "runs.tsv")
        with open(tsv, "w") as f:
            f.write("id\tseries\trun_dir\toverrides\n")
            f.write(f"a\tsq\t{root}/a\t\n")
            f.write(f"b\tsq\t{root}/b\tgenerators.column.height=0.04\n")
        out = os.path.join(root, "out")
        p = run_report(tsv, "--out", out)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("left out run b", p.stderr)
        with open(os.path.join(out, "report.json")) as f:
            rep = json.load(f)
        self.assertEqual([m["id"] for m in rep["runs_incomplete"]], ["b"])
        self.assertEqual(rep["runs_used"], 1)
        rows = read_csv(os.path.join(out, "runout_directions.csv"))
        self.assertEqual({r["complete"] for r in rows if r["id"] == "b"}, {"false"})
        classes = read_csv(os.path.join(out, "runout_classes.csv"))
        self.assertEqual({c["ids"] for c in classes}, {"a"})
        with open(os.path.join(out, "fss.json")) as f:
            fss = json.load(f)
        self.assertFalse(fss["fitted"])            # one run of one size: nothing to fit
        self.assertIsNone(fss["alpha_c_inf"])
        self.assertTrue(os.path.isfile(os.path.join(out, "fig2_square.png")))

    def assert_input_error(self, p, name):
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
        self.assertNotIn("Traceback", p.stderr)
        self.assertIn(name, p.stderr)
        self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)

    def test_bad_input(self):
        root = os.path.join(self.tmp, "bad")
        os.makedirs(root, exist_ok=True)
        out = os.path.join(root, "out")
        missing = os.path.join(root, "no_such.tsv")
        self.assert_input_error(run_report(missing, "--out", out), missing)
        bad_header = os.path.join(root, "bad_header.tsv")
        with open(bad_header, "w") as f:
            f.write("name\tdir\nx\ty\n")
        self.assert_input_error(run_report(bad_header, "--out", out), bad_header)
        bad_fields = os.path.join(root, "bad_fields.tsv")
        with open(bad_fields, "w") as f:
            f.write("id\tseries\trun_dir\toverrides\nonly_one_field\n")
        self.assert_input_error(run_report(bad_fields, "--out", out), bad_fields)
        empty = os.path.join(root, "empty.tsv")
        open(empty, "w").close()
        self.assert_input_error(run_report(empty, "--out", out), empty)
        # A run_dir without runout.json.
        os.makedirs(os.path.join(root, "r0"), exist_ok=True)
        no_json = os.path.join(root, "no_json.tsv")
        with open(no_json, "w") as f:
            f.write(f"id\tseries\trun_dir\toverrides\nr0\ts\t{root}/r0\t\n")
        self.assert_input_error(run_report(no_json, "--out", out), os.path.join(root, "r0", "runout.json"))
        # Malformed runout.json.
        os.makedirs(os.path.join(root, "r1"), exist_ok=True)
        with open(os.path.join(root, "r1", "runout.json"), "w") as f:
            f.write("{not json")
        bad_json = os.path.join(root, "bad_json.tsv")
        with open(bad_json, "w") as f:
            f.write(f"id\tseries\trun_dir\toverrides\nr1\ts\t{root}/r1\t\n")
        self.assert_input_error(run_report(bad_json, "--out", out), os.path.join(root, "r1", "runout.json"))
        # --skip-missing turns both into warnings, but then no run is usable: exit 2 naming the table.
        p = run_report(bad_json, "--out", out, "--skip-missing")
        self.assertEqual(p.returncode, 2)
        self.assertIn(bad_json, p.stderr)
        self.assertNotIn("Traceback", p.stderr)
        # Only incomplete runs: no usable run.
        rng = np.random.default_rng(2)
        make_run(os.path.join(root, "r2"), "square", 0.003, 0.2, 0.02, rng, complete=False)
        only_inc = os.path.join(root, "only_incomplete.tsv")
        with open(only_inc, "w") as f:
            f.write(f"id\tseries\trun_dir\toverrides\nr2\ts\t{root}/r2\t\n")
        p = run_report(only_inc, "--out", out)
        self.assertEqual(p.returncode, 2)
        self.assertIn(only_inc, p.stderr)
        self.assertNotIn("Traceback", p.stderr)
        # An unknown --fig7-run id.
        make_run(os.path.join(root, "r3"), "square", 0.003, 0.2, 0.02, rng)
        one = os.path.join(root, "one.tsv")
        with open(one, "w") as f:
            f.write(f"id\tseries\trun_dir\toverrides\nr3\ts\t{root}/r3\t\n")
        p = run_report(one, "--out", out, "--fig7-run", "nope", "--no-figures")
        self.assertEqual(p.returncode, 2)
        self.assertIn("nope", p.stderr)
        self.assertNotIn("Traceback", p.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
