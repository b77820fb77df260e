#!/usr/bin/env python3
"""The study report of many runs: tables, the paper's figures 2 to 10 and the finite-size scaling fit.

    python3 app/plots/report.py RUNS_TSV --out OUT_DIR [--alpha-c-inf X] [--no-figures]
                                [--heights H1,H2,H3,H4] [--fig7-run ID ...] [--fig8-run ID ...]
                                [--skip-missing] [--bootstrap N]

RUNS_TSV is tab-separated with the header `id  series  run_dir  overrides` (overrides: the run's
space-separated `key=value` --set strings, may be empty), one line per run; `talus report` writes it.
Each run_dir holds the `runout.json` of `talus analyze`. A relative run_dir is taken relative to the
folder of RUNS_TSV, else to the working directory.

Writes into OUT_DIR (every file atomically: NAME.part, then renamed):
  runout_directions.csv   one row per (run, measured direction)
  runout_classes.csv      one row per (run group = runs differing only in simulation.seed, direction class)
  fss.json                the finite-size scaling: nu, beta1, alpha_c_inf (fitted or given), its uncertainty
  report.json             counts, runs left out, files written
  fig2_square, fig3_triangle, fig4_rect6x3, fig5_rect8x2 (.png, .svg)  polar histograms, Rn-alpha, Rn-alpha_eff
  fig6_fronts, fig7_polar_time, fig8_deposits, fig9_rtilde, fig10_fss (.png, .svg)
app/plots/README.md says what each figure shows and what each CSV column holds.

Exit status: 0 written; 2 bad input (the message names the file), with no traceback.
"""
import argparse
import csv
import io
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
import matplotlib.ticker  # noqa: E402

NU = 1.39
BETA1 = 0.28
PROG = "report.py"

# The paper's colours (its \definecolor list). The paper's yellow (255,255,0) is unreadable as an open
# marker on white, so a darker yellow stands in for it.
MU_COLOURS = {0.1: "#0070C0", 0.2: "#00B050", 0.4: "#E6C200", 0.6: "#FF0000"}
EXTRA_COLOURS = ["#D0009A", "#00B0F0", "#760000", "#FFC000", "#7F7F7F", "#8C564B"]
PAPER_SHAPES = [("square", 2), ("triangle", 3), ("rect6x3", 4), ("rect8x2", 5)]
SHAPE_TITLES = {"square": "square", "triangle": "equilateral triangle", "rect6x3": "6 x 3 rectangle",
                "rect8x2": "8 x 2 rectangle", "circle": "circle"}
SHAPE_MARKERS = {"square": "s", "triangle": "^", "rect6x3": "o", "rect8x2": "D", "circle": "h", "polygon": "p"}
KIND_ORDER = ["edge", "short edge", "long edge", "vertex", "any"]
KIND_SHORT = {"edge": "e", "vertex": "v", "long edge": "el", "short edge": "es", "any": "any"}
KIND_LINE_COLOURS = {"edge": "#0070C0", "short edge": "#0070C0", "long edge": "#00B050", "vertex": "#FF0000",
                     "any": "#404040"}

DIR_COLUMNS = ["id", "series", "cross_section", "shape", "mu_p", "mu_w", "H", "d", "seed", "theta_deg", "kind",
               "R_i", "R_inf", "alpha", "alpha_eff", "Rn", "Rt", "fss_y", "fss_x", "R_inf_sector",
               "R_inf_link_1.05", "R_inf_link_1.5", "complete"]
CLASS_COLUMNS = ["series", "cross_section", "shape", "mu_p", "mu_w", "H", "d", "kind", "R_i", "alpha",
                 "n_directions", "n_seeds", "n_values", "R_inf_mean", "R_inf_std", "Rn_mean", "Rn_std",
                 "Rt_mean", "Rt_std", "alpha_eff_mean", "alpha_eff_std", "fss_y_mean", "fss_y_std", "fss_x",
                 "sector_rel_diff_mean", "link_rel_diff_mean", "seeds", "ids"]


class InputError(Exception):
    """Bad input: reported as one line, exit status 2."""


# ---------------------------------------------------------------------------------------------- helpers


def fnum(v):
    """A float or NaN from a JSON value (null, missing, bad -> NaN)."""
    if v is None or isinstance(v, bool):
        return math.nan
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def fmt(v):
    """A CSV cell: numbers to 10 significant digits, NaN/None empty, booleans true/false."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return "" if not math.isfinite(v) else f"{float(v):.10g}"
    return str(v)


def jsonable(v):
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, (np.floating, float)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def atomic_write_text(path, text):
    part = path + ".part"
    with open(part, "w", newline="") as f:
        f.write(text)
    os.replace(part, path)


def write_csv(path, columns, rows):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([fmt(r.get(c)) for c in columns])
    atomic_write_text(path, buf.getvalue())


def save_figure(fig, out_dir, stem, written):
    for ext in ("png", "svg"):
        path = os.path.join(out_dir, f"{stem}.{ext}")
        part = path + ".part"
        fig.savefig(part, format=ext, dpi=130 if ext == "png" else None)
        os.replace(part, path)
        written.append(os.path.basename(path))
    plt.close(fig)


def nanmean(a):
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    return float(a.mean()) if a.size else math.nan


def nanstd(a):
    """Sample standard deviation (ddof = 1) of the finite values; NaN for fewer than two."""
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    return float(a.std(ddof=1)) if a.size >= 2 else math.nan


def mu_colour(mu, extra_map):
    for k, c in MU_COLOURS.items():
        if math.isfinite(mu) and abs(mu - k) < 1e-6:
            return c
    key = round(mu, 6) if math.isfinite(mu) else None
    if key not in extra_map:
        extra_map[key] = EXTRA_COLOURS[len(extra_map) % len(EXTRA_COLOURS)]
    return extra_map[key]


def kind_rank(kind):
    return KIND_ORDER.index(kind) if kind in KIND_ORDER else len(KIND_ORDER)


def shape_title(shape):
    if shape in SHAPE_TITLES:
        return SHAPE_TITLES[shape]
    if shape.startswith("rect") and "x" in shape:
        return shape[4:].replace("x", " x ") + " cm rectangle"
    return shape


def cm(h):
    return f"{100 * h:g} cm" if math.isfinite(h) else "?"


# ----------------------------------------------------------------------------------------------- inputs


def read_runs_tsv(path):
    try:
        with open(path, newline="") as f:
            text = f.read()
    except OSError as err:
        raise InputError(f"{path}: cannot read the runs table: {err.strerror or err}")
    except UnicodeDecodeError:
        raise InputError(f"{path}: the runs table is not text")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{path}: the runs table is empty (expected the header id, series, run_dir, overrides)")
    header = [h.strip() for h in lines[0].split("\t")]
    need = ["id", "series", "run_dir", "overrides"]
    missing = [c for c in need if c not in header]
    if missing:
        raise InputError(f"{path}: line 1: the header lacks the column(s) {', '.join(missing)} "
                         f"(expected tab-separated id, series, run_dir, overrides)")
    col = {c: header.index(c) for c in need}
    entries, seen = [], set()
    base = os.path.dirname(os.path.abspath(path))
    header_seen = False
    for lineno, ln in enumerate(text.splitlines(), start=1):
        if not ln.strip() or ln.lstrip().startswith("#"):
            continue
        if not header_seen:
            header_seen = True
            continue
        fields = ln.split("\t")
        if len(fields) < len(header):
            # An empty last column may have lost its tab.
            if len(fields) == len(header) - 1 and col["overrides"] == len(header) - 1:
                fields.append("")
            else:
                raise InputError(f"{path}: line {lineno}: {len(fields)} tab-separated fields, "
                                 f"the header has {len(header)}")
        if len(fields) > len(header):
            raise InputError(f"{path}: line {lineno}: {len(fields)} tab-separated fields, "
                             f"the header has {len(header)}")
        rid, series, run_dir = (fields[col[c]].strip() for c in ("id", "series", "run_dir"))
        overrides = fields[col["overrides"]].strip()
        if not rid or not run_dir:
            raise InputError(f"{path}: line {lineno}: empty id or run_dir")
        if rid in seen:
            raise InputError(f"{path}: line {lineno}: the id {rid} appears twice")
        seen.add(rid)
        if not os.path.isabs(run_dir):
            cand = os.path.join(base, run_dir)
            run_dir = cand if os.path.exists(cand) else os.path.abspath(run_dir)
        tokens = overrides.split()
        seed = ""
        rest = []
        for t in tokens:
            k, eq, v = t.partition("=")
            if eq and k.strip() == "simulation.seed":
                seed = v.strip()
            else:
                rest.append(t)
        entries.append({"id": rid, "series": series, "run_dir": run_dir, "overrides": overrides,
                        "seed": seed, "group_key": (series, tuple(sorted(rest))), "line": lineno})
    if not entries:
        raise InputError(f"{path}: the runs table lists no run")
    return entries


def shape_of(cs):
    """(cross_section word, figure key) of a runout.json cross_section."""
    desc = str(cs.get("description", "") or "").strip().lower()
    word = desc.split()[0] if desc else "unknown"
    word = "".join(ch for ch in word if ch.isalpha()) or "unknown"
    if word != "rectangle":
        return word, word
    verts = np.asarray(cs.get("vertices") or [], dtype=float)
    if verts.ndim != 2 or len(verts) != 4:
        return word, "rectangle"
    sides = np.linalg.norm(np.roll(verts, -1, axis=0) - verts, axis=1)
    a, b = float(max(sides[0], sides[1])), float(min(sides[0], sides[1]))
    if b <= 0:
        return word, "rectangle"
    ratio = a / b
    if abs(ratio - 2.0) < 0.05 * 2.0:
        return word, "rect6x3"
    if abs(ratio - 4.0) < 0.05 * 4.0:
        return word, "rect8x2"
    return word, f"rect{100 * a:.3g}x{100 * b:.3g}"


def load_run(entry):
    """Reads run_dir/runout.json; returns (data, None) or (None, reason)."""
    path = os.path.join(entry["run_dir"], "runout.json")
    if not os.path.isdir(entry["run_dir"]):
        return None, f"{entry['run_dir']}: no such run directory"
    if not os.path.isfile(path):
        return None, f"{path}: missing (has `talus analyze` run?)"
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        return None, f"{path}: not readable JSON: {err}"
    if not isinstance(data, dict) or not isinstance(data.get("directions"), list) \
            or not isinstance(data.get("cross_section"), dict):
        return None, f"{path}: malformed (no cross_section or directions list)"
    data["_path"] = path
    data["_dropped"] = sanitize(data)
    return data, None


def _numbers(v, n=None):
    return isinstance(v, list) and (n is None or len(v) == n) and \
        all(x is None or (isinstance(x, (int, float)) and not isinstance(x, bool)) for x in v)


def _table(v, rows=None, cols=None):
    return isinstance(v, list) and (rows is None or len(v) == rows) and all(_numbers(r, cols) for r in v)


def sanitize(data):
    """Drops the figure inputs of runout.json that are not of the documented form; returns their names.

    The numbers of the tables (directions) are read field by field, NaN where a value is missing or not a
    number; the structures the figures read (histograms, fronts, height map, vertices) are kept only
    when they have the documented shape, so a malformed one costs a panel, not the report."""
    dropped = []
    ph = data.get("polar_histogram")
    if ph is not None:
        if not isinstance(ph, dict):
            data.pop("polar_histogram")
            dropped.append("polar_histogram")
        else:
            for key in ("initial", "final"):
                if key in ph and not (_numbers(ph[key]) and ph[key]):
                    ph.pop(key)
                    dropped.append(f"polar_histogram.{key}")
            fr = ph.get("frames")
            if fr is not None and not (isinstance(fr, dict) and _numbers(fr.get("time"))
                                       and _table(fr.get("histograms"), len(fr.get("time") or []))
                                       and fr["histograms"] and all(fr["histograms"])):
                ph.pop("frames")
                dropped.append("polar_histogram.frames")
    fr = data.get("fronts")
    if fr is not None:
        ok = isinstance(fr, dict) and _numbers(fr.get("time")) and _numbers(fr.get("theta_deg"))
        nt = len(fr["time"]) if ok else 0
        ok = ok and _table(fr.get("front"), len(fr["theta_deg"]), nt)
        if not ok:
            data.pop("fronts")
            dropped.append("fronts")
        elif "front_sector" in fr and not _table(fr["front_sector"], len(fr["theta_deg"]), nt):
            fr.pop("front_sector")
            dropped.append("fronts.front_sector")
    hm = data.get("height_map")
    if hm is not None:
        def count(k):
            v = hm.get(k)
            return v if isinstance(v, int) and not isinstance(v, bool) and v >= 0 else None
        ok = isinstance(hm, dict) and count("nx") is not None and count("ny") is not None \
            and all(isinstance(hm.get(k), (int, float)) and not isinstance(hm.get(k), bool)
                    for k in ("x0", "y0", "cell")) \
            and _numbers(hm.get("top"), hm["nx"] * hm["ny"])
        if not ok:
            data.pop("height_map")
            dropped.append("height_map")
    cs = data["cross_section"]
    if "vertices" in cs and not _table(cs["vertices"], None, 2):
        cs.pop("vertices")
        dropped.append("cross_section.vertices")
    return dropped


def direction_rows(entry, data, shape_word, shape, alpha_c_inf, nu, beta1):
    rows = []
    d = fnum(data.get("grain_size"))
    for k in data["directions"]:
        if not isinstance(k, dict):
            raise InputError(f"{data['_path']}: malformed directions entry {k!r}")
        r_i = fnum(k.get("R_i"))
        r_inf = fnum(k.get("R_inf"))
        rt = fnum(k.get("Rt"))
        ae = fnum(k.get("alpha_eff"))
        size = r_i / d if d > 0 else math.nan
        fss_y = rt * size ** (beta1 / nu) if size > 0 else math.nan
        fss_x = (ae - alpha_c_inf) * size ** (1 / nu) if (alpha_c_inf is not None and size > 0) else math.nan
        link = k.get("R_inf_link") if isinstance(k.get("R_inf_link"), dict) else {}
        link105 = math.nan
        link15 = math.nan
        for key, v in link.items():
            try:
                kv = float(key)
            except ValueError:
                continue
            if abs(kv - 1.05) < 1e-9:
                link105 = fnum(v)
            elif abs(kv - 1.5) < 1e-9:
                link15 = fnum(v)
        rows.append({
            "id": entry["id"], "series": entry["series"], "cross_section": shape_word, "shape": shape,
            "mu_p": fnum(data.get("mu_p")), "mu_w": fnum(data.get("mu_w")), "H": fnum(data.get("height")),
            "d": d, "seed": entry["seed"], "theta_deg": fnum(k.get("theta_deg")), "kind": str(k.get("kind", "")),
            "R_i": r_i, "R_inf": r_inf, "alpha": fnum(k.get("alpha")), "alpha_eff": ae, "Rn": fnum(k.get("Rn")),
            "Rt": rt, "fss_y": fss_y, "fss_x": fss_x, "R_inf_sector": fnum(k.get("R_inf_sector")),
            "R_inf_link_1.05": link105, "R_inf_link_1.5": link15, "complete": bool(data.get("complete")),
            "size": size,
        })
    return rows


# ---------------------------------------------------------------------------------------------- classes


def seed_order(seed):
    try:
        return (0, float(seed), "")
    except ValueError:
        return (1, 0.0, seed)


def build_classes(runs):
    """Run groups (the same series and overrides but simulation.seed) x direction class."""
    groups = {}
    for run in runs:
        groups.setdefault(run["entry"]["group_key"], []).append(run)
    classes = []
    for key, members in groups.items():
        members.sort(key=lambda r: (seed_order(r["entry"]["seed"]), r["entry"]["id"]))
        kinds = sorted({row["kind"] for r in members for row in r["rows"]}, key=lambda k: (kind_rank(k), k))
        first = members[0]
        for kind in kinds:
            rows = [row for r in members for row in r["rows"] if row["kind"] == kind]
            per_run = [sum(1 for row in r["rows"] if row["kind"] == kind) for r in members]
            r_inf = np.array([row["R_inf"] for row in rows])
            ok = np.isfinite(r_inf)
            vals = {q: np.array([row[q] for row in rows])[ok] for q in ("R_inf", "Rn", "Rt", "alpha_eff", "fss_y")}
            sector = np.array([abs(row["R_inf_sector"] - row["R_inf"]) / row["R_inf"] for row in rows])
            link = np.array([abs(row["R_inf_link_1.5"] - row["R_inf_link_1.05"]) / row["R_inf"] for row in rows])
            c = {
                "series": first["entry"]["series"], "cross_section": first["shape_word"], "shape": first["shape"],
                "mu_p": first["rows"][0]["mu_p"] if first["rows"] else math.nan,
                "mu_w": first["rows"][0]["mu_w"] if first["rows"] else math.nan,
                "H": fnum(first["data"].get("height")), "d": fnum(first["data"].get("grain_size")),
                "kind": kind, "R_i": nanmean([row["R_i"] for row in rows]),
                "alpha": nanmean([row["alpha"] for row in rows]),
                "n_directions": max(per_run) if per_run else 0, "n_seeds": len(members), "n_values": int(ok.sum()),
                "sector_rel_diff_mean": nanmean(sector), "link_rel_diff_mean": nanmean(link),
                "seeds": " ".join(r["entry"]["seed"] for r in members if r["entry"]["seed"]),
                "ids": " ".join(r["entry"]["id"] for r in members),
                "size": nanmean([row["size"] for row in rows]),
                "fss_x": nanmean([row["fss_x"] for row in rows]),
                "group_key": key,
            }
            for q, v in vals.items():
                c[q + "_mean"] = nanmean(v)
                c[q + "_std"] = nanstd(v)
            classes.append(c)
    rank = {s: i for i, (s, _) in enumerate(PAPER_SHAPES)}
    classes.sort(key=lambda c: (rank.get(c["shape"], len(rank)), c["shape"], c["series"], c["mu_p"], c["H"],
                                c["d"], kind_rank(c["kind"]), c["ids"]))
    return classes


# -------------------------------------------------------------------------------------------------- FSS


def fss_points(runs):
    """One point per (run, direction class): the class's alpha_eff, R_i/d, mean fss_y; run index."""
    pts = []
    for ri, run in enumerate(runs):
        by_kind = {}
        for row in run["rows"]:
            by_kind.setdefault(row["kind"], []).append(row)
        for kind, rows in by_kind.items():
            y = nanmean([r["fss_y"] for r in rows])
            ae = nanmean([r["alpha_eff"] for r in rows])
            size = nanmean([r["size"] for r in rows])
            if math.isfinite(y) and math.isfinite(ae) and math.isfinite(size) and size > 0:
                pts.append((ae, size, y, ri))
    if not pts:
        return np.zeros((0,)), np.zeros((0,)), np.zeros((0,)), np.zeros((0,), dtype=int)
    a = np.array(pts, dtype=float)
    return a[:, 0], a[:, 1], a[:, 2], a[:, 3].astype(int)


class Collapse:
    """The scatter of a finite-size-scaling collapse as a function of alpha_c_inf.

    For a candidate alpha_c_inf every point gets A = (alpha_eff - alpha_c_inf) (R_i/d)^(1/nu) and
    u = log y. Each point's u is predicted by a local-linear (tricube-weighted) fit through its k nearest
    neighbours in A among the points of *other* system sizes (R_i/d differing by more than 1 %), used
    only where the point lies between those neighbours (interpolation). The scatter is the mean squared
    residual over the points so predicted; a candidate where fewer than half the largest such count are
    predicted (the sizes no longer overlap in A) is not valid."""

    def __init__(self, ae, size, y, nu, k=None):
        self.ae = np.asarray(ae, float)
        self.g = np.asarray(size, float) ** (1.0 / nu)
        self.u = np.log(np.asarray(y, float))
        logs = np.log(np.asarray(size, float))
        n = len(self.u)
        self.other = np.abs(logs[:, None] - logs[None, :]) > 0.01
        self.k = k if k is not None else int(max(3, min(10, n // 8)))

    def residuals(self, a):
        A = (self.ae - a) * self.g
        n = len(A)
        D = np.abs(A[None, :] - A[:, None])
        D = np.where(self.other, D, np.inf)
        n_other = self.other.sum(axis=1)
        k = min(self.k, int(n_other.max()) if n else 0)
        if k < 2:
            return np.full(n, np.nan)
        idx = np.argpartition(D, k - 1, axis=1)[:, :k]
        dist = np.take_along_axis(D, idx, axis=1)
        fin = np.isfinite(dist)
        x = A[idx] - A[:, None]
        yv = self.u[idx]
        h = np.max(np.where(fin, dist, 0), axis=1) * 1.1 + 1e-12
        w = np.where(fin, (1 - np.clip(dist / h[:, None], 0, 1) ** 3) ** 3, 0.0)
        xs = np.where(fin, x, 0.0)
        bracket = (np.min(np.where(fin, xs, np.inf), axis=1) <= 0) & (np.max(np.where(fin, xs, -np.inf), axis=1) >= 0)
        s0, s1, s2 = w.sum(1), (w * xs).sum(1), (w * xs * xs).sum(1)
        t0, t1 = (w * yv).sum(1), (w * xs * yv).sum(1)
        det = s0 * s2 - s1 * s1
        with np.errstate(divide="ignore", invalid="ignore"):
            pred = np.where(np.abs(det) > 1e-12 * np.maximum(s0 * s2, 1e-300), (s2 * t0 - s1 * t1) / det, t0 / s0)
        ok = bracket & (fin.sum(1) >= 2) & (s0 > 0) & np.isfinite(pred)
        return np.where(ok, self.u - pred, np.nan)

    def scan(self, grid):
        s = np.empty(len(grid))
        nc = np.empty(len(grid), dtype=int)
        for i, a in enumerate(grid):
            r = self.residuals(a)
            m = np.isfinite(r)
            nc[i] = m.sum()
            s[i] = float(np.mean(r[m] ** 2)) if nc[i] else np.inf
        return s, nc


def smooth_curve(A, u, grid, k=None):
    """Local-linear tricube smoother of u(A) through all points, at the grid."""
    n = len(A)
    k = k if k is not None else int(min(max(6, round(0.3 * n)), 80))
    k = min(k, n)
    out = np.full(len(grid), np.nan)
    for i, a in enumerate(grid):
        dist = np.abs(A - a)
        idx = np.argsort(dist)[:k]
        x = A[idx] - a
        h = dist[idx].max() * 1.1 + 1e-12
        w = (1 - np.clip(np.abs(x) / h, 0, 1) ** 3) ** 3
        s0, s1, s2 = w.sum(), (w * x).sum(), (w * x * x).sum()
        t0, t1 = (w * u[idx]).sum(), (w * x * u[idx]).sum()
        det = s0 * s2 - s1 * s1
        out[i] = (s2 * t0 - s1 * t1) / det if abs(det) > 1e-12 * max(s0 * s2, 1e-300) else t0 / s0
    return out


def fit_alpha_c(col, lo, hi, n_coarse=241, n_fine=61):
    """Grid scan over [lo, hi], then a finer scan around the minimum; (a_opt, s_min, nc, grid, s, nc_all)."""
    grid = np.linspace(lo, hi, n_coarse)
    s, nc = col.scan(grid)
    valid = np.isfinite(s) & (nc >= max(3, 0.5 * nc.max()))
    if not valid.any():
        return None
    s_valid = np.where(valid, s, np.inf)
    i = int(np.argmin(s_valid))
    step = grid[1] - grid[0]
    fine = np.linspace(grid[i] - 2 * step, grid[i] + 2 * step, n_fine)
    sf, ncf = col.scan(fine)
    validf = np.isfinite(sf) & (ncf >= max(3, 0.5 * nc.max()))
    allg = np.concatenate([grid, fine])
    alls = np.concatenate([s_valid, np.where(validf, sf, np.inf)])
    alln = np.concatenate([nc, ncf])
    order = np.argsort(allg, kind="stable")
    allg, alls, alln = allg[order], alls[order], alln[order]
    j = int(np.argmin(alls))
    return {"a": float(allg[j]), "s_min": float(alls[j]), "n_used": int(alln[j]), "grid": allg, "s": alls,
            "n": alln, "coarse_step": float(step), "at_edge": bool(i == 0 or i == len(grid) - 1 or
                                                                   not valid[max(i - 1, 0)] or
                                                                   not valid[min(i + 1, len(grid) - 1)])}


def profile_interval(res, factor):
    """The connected range around the optimum where the scatter <= s_min * factor (crossings interpolated)."""
    g, s, j = res["grid"], res["s"], int(np.argmin(res["s"]))
    thr = res["s_min"] * factor
    lo_i = j
    while lo_i > 0 and s[lo_i - 1] <= thr:
        lo_i -= 1
    hi_i = j
    while hi_i < len(g) - 1 and s[hi_i + 1] <= thr:
        hi_i += 1

    def cross(i_in, i_out):
        if not np.isfinite(s[i_out]):
            return g[i_in]
        t = (thr - s[i_in]) / (s[i_out] - s[i_in]) if s[i_out] != s[i_in] else 0.0
        return g[i_in] + t * (g[i_out] - g[i_in])

    lo = cross(lo_i, lo_i - 1) if lo_i > 0 else g[0]
    hi = cross(hi_i, hi_i + 1) if hi_i < len(g) - 1 else g[-1]
    return float(lo), float(hi), bool(lo_i == 0 or hi_i == len(g) - 1)


def run_fss(runs, alpha_c_given, nu, beta1, n_boot, seed=12345):
    ae, size, y, run_idx = fss_points(runs)
    out = {"nu": nu, "beta1": beta1, "alpha_c_inf": alpha_c_given, "fitted": False, "uncertainty": None,
           "interval": None, "scatter_min": None, "scatter_definition":
               "mean squared residual of ln(y), y = Rt (R_i/d)^(beta1/nu), each (run, direction class) point "
               "predicted by a local-linear tricube fit through its nearest neighbours in A among the points "
               "of other R_i/d (interpolation only)",
           "n_points_total": int(len(y)), "n_points": 0, "n_points_nonpositive": int(np.sum(y <= 0)),
           "n_sizes": 0, "n_runs": len(runs), "note": None, "curve": None}
    pos = y > 0
    ae, size, y, run_idx = ae[pos], size[pos], y[pos], run_idx[pos]
    out["n_points"] = int(len(y))
    logs = np.round(np.log(size) / 0.01) if len(size) else np.array([])
    out["n_sizes"] = int(len(np.unique(logs)))
    if len(y) == 0:
        out["note"] = "no point with a positive fss_y"
        return out
    col = Collapse(ae, size, y, nu)
    out["k_neighbours"] = col.k
    if alpha_c_given is None:
        if len(y) < 5 or out["n_sizes"] < 2:
            out["note"] = (f"alpha_c_inf not fitted: {len(y)} point(s) of {out['n_sizes']} system size(s) R_i/d; "
                           "a fit needs at least 5 points of 2 sizes (give --alpha-c-inf)")
        else:
            span = float(ae.max() - ae.min()) or 1.0
            lo, hi = float(ae.min() - 0.5 * span), float(ae.max() + 0.5 * span)
            res = fit_alpha_c(col, lo, hi)
            if res is None:
                out["note"] = "alpha_c_inf not fitted: the system sizes never overlap in A"
            else:
                factor = 1.0 + math.sqrt(2.0 / max(res["n_used"], 1))
                plo, phi, p_edge = profile_interval(res, factor)
                out.update({"alpha_c_inf": res["a"], "fitted": True, "scatter_min": res["s_min"],
                            "n_points_predicted": res["n_used"], "scan_range": [lo, hi],
                            "scan_step": res["coarse_step"],
                            "profile": {"factor": factor, "interval": [plo, phi],
                                        "definition": "alpha_c_inf where the scatter <= its minimum x "
                                                      "(1 + sqrt(2 / n_predicted)), one standard error of a "
                                                      "variance estimated from n_predicted residuals"}})
                if res["at_edge"] or p_edge:
                    out["note"] = "the optimum or its interval reaches the edge of the scan or of the valid range"
                boot = []
                if n_boot > 0:
                    rng = np.random.default_rng(seed)
                    runs_present = np.unique(run_idx)
                    width = max(6 * max(phi - plo, res["coarse_step"]), 20 * res["coarse_step"])
                    for _ in range(n_boot):
                        pick = rng.choice(runs_present, size=len(runs_present), replace=True)
                        sel = np.concatenate([np.nonzero(run_idx == r)[0] for r in pick])
                        if len(np.unique(np.round(np.log(size[sel]) / 0.01))) < 2:
                            continue
                        bc = Collapse(ae[sel], size[sel], y[sel], nu, k=col.k)
                        br = fit_alpha_c(bc, res["a"] - width / 2, res["a"] + width / 2, n_coarse=41, n_fine=21)
                        if br is not None:
                            boot.append(br["a"])
                b = np.array(boot)
                blo, bhi = (float(np.percentile(b, 16)), float(np.percentile(b, 84))) if len(b) >= 5 else (plo, phi)
                out["bootstrap"] = {"n": int(len(b)), "over": "runs (resampled with replacement)",
                                    "std": float(b.std(ddof=1)) if len(b) >= 2 else None,
                                    "p16": blo if len(b) >= 5 else None, "p84": bhi if len(b) >= 5 else None}
                ilo, ihi = min(plo, blo), max(phi, bhi)
                out["interval"] = [ilo, ihi]
                out["uncertainty"] = max(res["a"] - ilo, ihi - res["a"])
                out["uncertainty_definition"] = ("half the width, about alpha_c_inf, of the union of the profile "
                                                 "interval and the bootstrap's 16-84 percentile range: "
                                                 "max(alpha_c_inf - lo, hi - alpha_c_inf)")
                out["scan"] = {"alpha_c_inf": res["grid"][np.isfinite(res["s"])].tolist(),
                               "scatter": res["s"][np.isfinite(res["s"])].tolist()}
    else:
        r = col.residuals(alpha_c_given)
        m = np.isfinite(r)
        out["scatter_min"] = float(np.mean(r[m] ** 2)) if m.any() else None
        out["n_points_predicted"] = int(m.sum())
    a = out["alpha_c_inf"]
    if a is not None:
        A = (ae - a) * size ** (1 / nu)
        grid = np.linspace(A.min(), A.max(), 200)
        f = np.exp(smooth_curve(A, np.log(y), grid))
        out["curve"] = {"A": grid.tolist(), "F": f.tolist(),
                        "definition": "local-linear tricube smoother of ln(y) against A through all points"}
    return out


# ---------------------------------------------------------------------------------------------- figures


class Style:
    def __init__(self):
        self.extra = {}

    def colour(self, mu):
        return mu_colour(mu, self.extra)

    def marker(self, shape, kind, mu, ms=7):
        c = self.colour(mu)
        base = SHAPE_MARKERS.get(shape, "v" if shape.startswith("rect") else "p")
        if shape.startswith("rect") or shape == "rectangle":
            if kind == "vertex":
                m = "+" if shape == "rect8x2" else "x"
                return dict(marker=m, ls="", color=c, mec=c, mfc=c, ms=ms + 1, mew=1.6)
            if kind == "long edge":
                return dict(marker=base, ls="", color=c, mec=c, mfc="white", ms=ms, mew=1.4)
            return dict(marker=base, ls="", color=c, mec="black", mfc=c, ms=ms, mew=0.8)
        if kind == "vertex":
            return dict(marker=base, ls="", color=c, mec=c, mfc="white", ms=ms, mew=1.4)
        return dict(marker=base, ls="", color=c, mec="black", mfc=c, ms=ms, mew=0.8)

    def grey_marker(self, shape, kind, ms=7):
        st = self.marker(shape, kind, 0.0, ms)
        g = "#404040"
        st.update(color=g, mec=g if st["mfc"] == "white" or st["marker"] in "x+" else "black")
        if st["mfc"] != "white":
            st["mfc"] = "#808080" if st["marker"] not in "x+" else g
        return st


def kind_label(shape, kind):
    if kind == "any":
        return "all directions"
    return f"{kind} ({KIND_SHORT.get(kind, kind)})"


def legends(ax, style, items, mus, fontsize=7, outside=False, extra=()):
    """Two legends: direction classes (grey markers; plus extra (handle, label)s) and mu_p (colours)."""
    h1 = [Line2D([], [], **style.grey_marker(s, k)) for s, k in items]
    l1 = [(shape_title(s) + ", " if len({s for s, _ in items}) > 1 else "") + kind_label(s, k)
          for s, k in items]
    h1 += [h for h, _ in extra]
    l1 += [lab for _, lab in extra]
    h2 = [Line2D([], [], marker="o", ls="", mfc=style.colour(m), mec="black", ms=7) for m in mus]
    l2 = [f"$\\mu_p$ = {m:g}" for m in mus]
    if outside:
        leg1 = ax.legend(h1, l1, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=fontsize,
                         title="direction", title_fontsize=fontsize)
        ax.add_artist(leg1)
        fig = ax.figure
        fig.canvas.draw()
        bb = leg1.get_window_extent().transformed(ax.transAxes.inverted())
        ax.legend(h2, l2, loc="upper left", bbox_to_anchor=(1.02, bb.y0 - 0.03), fontsize=fontsize,
                  title="friction", title_fontsize=fontsize)
    else:
        leg1 = ax.legend(h1, l1, loc="upper left", fontsize=fontsize)
        ax.add_artist(leg1)
        ax.legend(h2, l2, loc="lower right", fontsize=fontsize)


def plain_log_ticks(axis):
    """Log-axis labels as plain numbers (0.5, 1, 2, 5, 10), not powers of ten."""
    axis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))

    def minor(v, _):
        lo, hi = sorted(axis.get_view_interval())
        narrow = lo > 0 and hi / lo < 12
        m = round(v / 10 ** math.floor(math.log10(v) + 1e-9), 6) if v > 0 else 0
        return f"{v:g}" if m in ((2, 3, 4, 5, 7) if narrow else (2, 5)) else ""
    axis.set_minor_formatter(matplotlib.ticker.FuncFormatter(minor))


def plot_classes(ax, style, classes, xq, yq, log_x=True, log_y="auto"):
    """Class means with error bars (sample std over equivalent directions and seeds)."""
    ys = []
    for c in sorted(classes, key=lambda c: (kind_rank(c["kind"]), c["mu_p"])):
        x = c[xq] if xq in c else math.nan
        y, e = c[yq + "_mean"], c[yq + "_std"]
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        st = style.marker(c["shape"], c["kind"], c["mu_p"])
        ax.errorbar([x], [y], yerr=[e] if math.isfinite(e) else None, elinewidth=0.8, capsize=2,
                    ecolor=st["color"], zorder=3 if st["mfc"] == "white" else 2, **st)
        ys.append(y)
    if log_x:
        ax.set_xscale("log")
        plain_log_ticks(ax.xaxis)
    if log_y == "auto":
        log_y = bool(ys) and min(ys) > 0
    if log_y:
        ax.set_yscale("log")
        plain_log_ticks(ax.yaxis)
    else:
        ax.axhline(0, color="0.6", lw=0.6, zorder=0)
    ax.grid(alpha=0.3, which="both", lw=0.4)
    return log_y


def polar_bars(ax, fractions, colour="#4F81BD", initial=None, rmax=None):
    f = 100 * np.asarray([fnum(v) for v in fractions], dtype=float)
    bins = len(f)
    width = 2 * math.pi / bins
    theta = (np.arange(bins) + 0.5) * width   # bin k is (k w, (k+1) w]
    ax.bar(theta, np.nan_to_num(f), width=width, color=colour, edgecolor="k", linewidth=0.25, alpha=0.9)
    if initial is not None:
        g = 100 * np.asarray([fnum(v) for v in initial], dtype=float)
        th = np.append(theta, theta[0] + 2 * math.pi)
        ax.plot(th, np.append(g, g[0]), color="0.3", lw=0.8, ls="--", alpha=0.7)
    if rmax:
        ax.set_ylim(0, rmax)
    ax.tick_params(labelsize=7)
    ax.set_rlabel_position(22.5)
    ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
    ax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g%%"))


def select_mu(runs):
    mus = [r["rows"][0]["mu_p"] for r in runs if r["rows"]]
    if any(abs(m - 0.4) < 1e-6 for m in mus):
        return 0.4
    if not mus:
        return math.nan
    vals, counts = np.unique(np.round(mus, 6), return_counts=True)
    return float(vals[int(np.argmax(counts))])


def pick_heights(runs_mu, wanted):
    """The (height, runs of one run group) to show: the nearest present height to each wanted one, or four
    spread ones. Where several run groups have that height (other grain sizes or series), the one of the
    smallest grains (the most resolved), then of the most seeds."""
    groups = {}
    for r in runs_mu:
        h = fnum(r["data"].get("height"))
        if math.isfinite(h):
            groups.setdefault(round(h, 9), {}).setdefault(r["entry"]["group_key"], []).append(r)
    by_h = {}
    for h, gs in groups.items():
        by_h[h] = min(gs.values(), key=lambda rs: (np.nan_to_num(fnum(rs[0]["data"].get("grain_size")), nan=1e9),
                                                   -len(rs), rs[0]["entry"]["id"]))
        by_h[h].sort(key=lambda r: (seed_order(r["entry"]["seed"]), r["entry"]["id"]))
    hs = sorted(by_h)
    if not hs:
        return []
    if wanted:
        chosen = []
        for w in wanted:
            h = min(hs, key=lambda x: abs(x - w))
            if h not in chosen:
                chosen.append(h)
    elif len(hs) <= 4:
        chosen = hs
    else:
        chosen = [hs[int(round(i))] for i in np.linspace(0, len(hs) - 1, 4)]
        chosen = sorted(set(chosen))
    return [(h, by_h[h]) for h in chosen]


def fig_shape(out_dir, stem, shape, runs, classes, style, heights, written, notes):
    mu = select_mu(runs)
    runs_mu = [r for r in runs if r["rows"] and abs(r["rows"][0]["mu_p"] - mu) < 1e-6]
    picks = pick_heights(runs_mu, heights)
    fig = plt.figure(figsize=(15, 8.8))
    gs = fig.add_gridspec(2, 4, height_ratios=[1, 1.1], hspace=0.25, wspace=0.32)
    letters = "abcdef"
    panels = []
    if len(picks) < 4 and runs_mu:
        panels.append(("initial", picks[0][1] if picks else runs_mu[:1]))
    for h, rs in picks:
        panels.append((h, rs))
    panels = panels[:4]
    hists = []
    for what, rs in panels:
        key = "initial" if what == "initial" else "final"
        hs = [(r["data"].get("polar_histogram") or {}).get(key) for r in rs]
        hs = [np.asarray([fnum(v) for v in h], float) for h in hs if isinstance(h, list) and h]
        hists.append(np.mean(hs, axis=0) if hs else None)
    rmax = max([100 * np.nanmax(h) for h in hists if h is not None] + [0]) * 1.08 or None
    for i in range(4):
        ax = fig.add_subplot(gs[0, i], projection="polar")
        if i >= len(panels) or hists[i] is None:
            ax.set_axis_off()
            ax.text(0.5, 0.5, "no run", transform=ax.transAxes, ha="center")
            continue
        what, rs = panels[i]
        init = None
        if what != "initial":
            hi = [(r["data"].get("polar_histogram") or {}).get("initial") for r in rs]
            hi = [np.asarray([fnum(v) for v in h], float) for h in hi if isinstance(h, list) and h]
            init = np.mean(hi, axis=0) if hi else None
        polar_bars(ax, hists[i], colour="#9BBB59" if what == "initial" else "#4F81BD", initial=init, rmax=rmax)
        nseed = f", mean of {len(rs)} seeds" if len(rs) > 1 else ""
        if len({fnum(r["data"].get("grain_size")) for r in runs}) > 1:
            nseed += f", d = {100 * fnum(rs[0]['data'].get('grain_size')):.3g} cm"
        title = "initial state" if what == "initial" else f"$H_i$ = {cm(what)}"
        ax.set_title(f"({letters[i]}) {title}\n$\\mu_p$ = {mu:g}{nseed}", fontsize=9, pad=12)
    sc = [c for c in classes if c["shape"] == shape]
    items = sorted({(c["shape"], c["kind"]) for c in sc}, key=lambda t: kind_rank(t[1]))
    mus = sorted({c["mu_p"] for c in sc})
    ax_e = fig.add_subplot(gs[1, 0:2])
    ax_f = fig.add_subplot(gs[1, 2:4])
    ly = plot_classes(ax_e, style, sc, "alpha", "Rn")
    plot_classes(ax_f, style, sc, "alpha_eff_mean", "Rn", log_y=ly)
    ax_e.set_xlabel(r"initial aspect ratio $\alpha = H_i / R_i$")
    ax_f.set_xlabel(r"effective aspect ratio $\alpha_{\mathrm{eff}} = \alpha\,(\mu_w + 2\mu_p)^{-1/2}$")
    for ax, L in ((ax_e, "e"), (ax_f, "f")):
        ax.set_ylabel(r"$\mathcal{R} = (R_\infty - R_i) / R_i$")
        ax.set_title(f"({L})", loc="left", fontsize=10)
    legends(ax_f, style, items, mus, outside=True)
    fig.suptitle(f"{shape_title(shape)} cross-section\n(a)-(d) final polar histograms, % of grains "
                 f"per 3.6° sector (dashed: initial); (e), (f) normalised run-out per direction class "
                 f"(class means; bars: sample std over equivalent directions and seeds)", fontsize=10)
    fig.subplots_adjust(left=0.06, right=0.85, top=0.88, bottom=0.07)
    save_figure(fig, out_dir, stem, written)


def grid_axes(n, polar=False, size=(5.2, 4.4), max_cols=2, layout=None):
    cols = min(max_cols, n)
    rows = int(math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(size[0] * cols, size[1] * rows), squeeze=False,
                             subplot_kw={"projection": "polar"} if polar else None, layout=layout)
    flat = list(axes.ravel())
    for ax in flat[n:]:
        ax.set_axis_off()
    return fig, flat[:n]


def tallest(runs, need=None):
    cand = [r for r in runs if need is None or need(r)]
    if not cand:
        return None
    mu = select_mu(cand)
    return max(cand, key=lambda r: (np.nan_to_num(fnum(r["data"].get("height")), nan=-1.0),
                                    bool(r["rows"]) and abs(r["rows"][0]["mu_p"] - mu) < 1e-6,
                                    -cand.index(r)))


def fig_fronts(out_dir, by_shape, style, heights, written, notes):
    shapes = list(by_shape)
    panels = []
    used_sector = False
    for shape in shapes:
        runs = by_shape[shape]
        mu = select_mu(runs)
        rs = [r for r in runs if r["rows"] and abs(r["rows"][0]["mu_p"] - mu) < 1e-6
              and isinstance(r["data"].get("fronts"), dict) and r["data"]["fronts"].get("time")]
        picks = pick_heights(rs, heights)
        if not picks:
            continue
        chosen = [picks[0]] if len(picks) == 1 else [picks[0], picks[-1]]
        for h, group in chosen:
            panels.append((shape, h, group[0]))
    if not panels:
        notes.append("fig6_fronts: no run has fronts; figure skipped")
        return
    ncols = 2 if any(len([p for p in panels if p[0] == s]) > 1 for s in shapes) else 1
    rows = [s for s in shapes if any(p[0] == s for p in panels)]
    fig, axes = plt.subplots(len(rows), ncols, figsize=(6.2 * ncols, 3.6 * len(rows)), squeeze=False)
    letter = iter("abcdefghijklmnopqrstuvwxyz")
    for ri, shape in enumerate(rows):
        ps = [p for p in panels if p[0] == shape]
        for ci in range(ncols):
            ax = axes[ri][ci]
            if ci >= len(ps):
                ax.set_axis_off()
                continue
            _, h, run = ps[ci]
            fr = run["data"]["fronts"]
            t = np.asarray([fnum(v) for v in fr["time"]])
            key = "front_sector" if isinstance(fr.get("front_sector"), list) and fr["front_sector"] else "front"
            used_sector |= key == "front_sector"
            thetas = [fnum(v) for v in fr.get("theta_deg", [])]
            kinds = {}
            for row in run["rows"]:
                kinds[round(row["theta_deg"], 3)] = row["kind"]
            seen = set()
            for k, th in enumerate(thetas):
                if k >= len(fr[key]):
                    break
                f = 100 * np.asarray([fnum(v) for v in fr[key][k]])
                kind = kinds.get(round(th, 3), "any")
                lab = kind_label(shape, kind) if kind not in seen else None
                seen.add(kind)
                ls = {"vertex": "--", "long edge": "-."}.get(kind, "-")
                ax.plot(t[:len(f)], f, color=KIND_LINE_COLOURS.get(kind, "0.3"), ls=ls, lw=1.1, alpha=0.85,
                        label=lab)
            ax.set_xlabel("time [s]")
            ax.set_ylabel("front position [cm]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="lower right")
            ax.set_title(f"({next(letter)}) {shape_title(shape)}, $H_i$ = {cm(h)}, "
                         f"$\\mu_p$ = {run['rows'][0]['mu_p']:g}  [{run['entry']['id']}]", fontsize=9)
    rule = "sector rule (fronts.front_sector)" if used_sector else "ray rule (fronts.front)"
    fig.suptitle(f"Front position against time in each measured direction; {rule}", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    save_figure(fig, out_dir, "fig6_fronts", written)


def resolve_chosen(ids, runs_by_id, what):
    chosen = {}
    for rid in ids or []:
        if rid not in runs_by_id:
            raise InputError(f"{what}: no usable run with the id {rid} in the runs table")
        r = runs_by_id[rid]
        chosen[r["shape"]] = r
    return chosen


def has_frames(r):
    fr = (r["data"].get("polar_histogram") or {}).get("frames")
    return isinstance(fr, dict) and isinstance(fr.get("histograms"), list) and len(fr["histograms"]) > 0 \
        and isinstance(fr.get("time"), list)


def fig_polar_time(out_dir, by_shape, chosen, written, notes, n_times=5):
    rows = []
    for shape, runs in by_shape.items():
        r = chosen.get(shape) or tallest(runs, need=has_frames)
        if r is not None and has_frames(r):
            rows.append((shape, r))
        elif shape in chosen:
            notes.append(f"fig7_polar_time: run {chosen[shape]['entry']['id']} has no polar_histogram.frames")
    if not rows:
        notes.append("fig7_polar_time: no run has polar_histogram.frames (an optional field of runout.json); "
                     "figure skipped")
        return
    fig, axes = plt.subplots(len(rows), n_times, figsize=(3.0 * n_times, 3.3 * len(rows)), squeeze=False,
                             subplot_kw={"projection": "polar"})
    for ri, (shape, r) in enumerate(rows):
        fr = r["data"]["polar_histogram"]["frames"]
        t = [fnum(v) for v in fr["time"]]
        nf = min(len(t), len(fr["histograms"]))
        picks = sorted(set(int(round(i)) for i in np.linspace(0, nf - 1, min(n_times, nf))))
        hs = [np.asarray([fnum(v) for v in fr["histograms"][i]], float) for i in picks]
        rmax = max(100 * np.nanmax(h) for h in hs) * 1.08
        for ci in range(n_times):
            ax = axes[ri][ci]
            if ci >= len(picks):
                ax.set_axis_off()
                continue
            polar_bars(ax, hs[ci], rmax=rmax)
            ax.set_title(f"t = {t[picks[ci]]:.3g} s", fontsize=9, pad=10)
        axes[ri][0].text(-0.35, 0.5, f"({'abcdefgh'[ri]}) {shape_title(shape)}\n"
                                     f"$H_i$ = {cm(fnum(r['data'].get('height')))}, "
                                     f"$\\mu_p$ = {r['rows'][0]['mu_p']:g}\n[{r['entry']['id']}]",
                         transform=axes[ri][0].transAxes, ha="center", va="center", rotation=90, fontsize=9)
    fig.suptitle("Polar histograms (% of grains per 3.6° sector) of tall columns at several times; "
                 "panels of a row share the radial scale", fontsize=10)
    fig.tight_layout(rect=(0.03, 0, 1, 0.96))
    save_figure(fig, out_dir, "fig7_polar_time", written)


def has_map(r):
    hm = r["data"].get("height_map")
    return isinstance(hm, dict) and hm.get("nx") and hm.get("ny") and isinstance(hm.get("top"), list) \
        and len(hm["top"]) == hm["nx"] * hm["ny"]


def fig_deposits(out_dir, by_shape, chosen, written, notes):
    items = []
    for shape, runs in by_shape.items():
        r = chosen.get(shape) or tallest(runs, need=has_map)
        if r is not None and has_map(r):
            items.append((shape, r))
    if not items:
        notes.append("fig8_deposits: no run has a height map; figure skipped")
        return
    fig, axes = grid_axes(len(items), size=(5.6, 5.0), layout="constrained")
    for i, (shape, r) in enumerate(items):
        ax = axes[i]
        hm = r["data"]["height_map"]
        nx, ny, cell = int(hm["nx"]), int(hm["ny"]), fnum(hm["cell"])
        top = np.array([fnum(v) for v in hm["top"]], dtype=float).reshape(ny, nx)
        x = 100 * (fnum(hm["x0"]) + (np.arange(nx) + 0.5) * cell)
        y = 100 * (fnum(hm["y0"]) + (np.arange(ny) + 0.5) * cell)
        z = np.ma.masked_invalid(100 * top)
        if z.count() >= 4 and nx >= 2 and ny >= 2:
            cs = ax.contourf(x, y, z, levels=12, cmap="viridis")
            ax.contour(x, y, z, levels=cs.levels, colors="k", linewidths=0.25)
            fig.colorbar(cs, ax=ax, label="deposit height [cm]", shrink=0.9)
        poly = r["data"]["cross_section"].get("vertices")
        if poly:
            p = 100 * np.asarray(list(poly) + [poly[0]], dtype=float)
            ax.plot(p[:, 0], p[:, 1], color="white", lw=2.4)
            ax.plot(p[:, 0], p[:, 1], color="red", lw=1.2, ls="--", label="initial cross-section")
            ax.legend(loc="upper right", fontsize=7)
        ax.set_aspect("equal")
        ax.set_xlabel("x [cm]")
        ax.set_ylabel("y [cm]")
        ax.set_title(f"({'abcdefgh'[i % 8]}) {shape_title(shape)}, $H_i$ = "
                     f"{cm(fnum(r['data'].get('height')))}, $\\mu_p$ = {r['rows'][0]['mu_p']:g}\n"
                     f"[{r['entry']['id']}]", fontsize=9)
    fig.suptitle("Final deposits: height of the highest deposit grain's top per cell", fontsize=10)

    save_figure(fig, out_dir, "fig8_deposits", written)


def fig_rtilde(out_dir, shapes, classes, style, written):
    fig, axes = grid_axes(len(shapes), size=(6.6, 4.6))
    for i, shape in enumerate(shapes):
        ax = axes[i]
        sc = [c for c in classes if c["shape"] == shape]
        plot_classes(ax, style, sc, "alpha_eff_mean", "Rt")
        ax.set_xlabel(r"$\alpha_{\mathrm{eff}}$")
        ax.set_ylabel(r"$\tilde{\mathcal{R}} = (R_\infty - R_i) / R_{\mathrm{equiv}}$")
        ax.set_title(f"({'abcdefgh'[i % 8]}) {shape_title(shape)}", fontsize=10)
        items = sorted({(c["shape"], c["kind"]) for c in sc}, key=lambda t: kind_rank(t[1]))
        legends(ax, style, items, sorted({c["mu_p"] for c in sc}), fontsize=6.5)
    fig.suptitle(r"Equivalent normalised run-out $\tilde{\mathcal{R}}$ against $\alpha_{\mathrm{eff}}$, "
                 r"$R_{\mathrm{equiv}} = \sqrt{A_c/\pi}$ (class means; bars: sample std)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save_figure(fig, out_dir, "fig9_rtilde", written)


def fig_fss(out_dir, classes, fss, style, written, notes):
    a = fss.get("alpha_c_inf")
    if a is None:
        notes.append("fig10_fss: no alpha_c_inf (" + (fss.get("note") or "not fitted") + "); figure skipped")
        return
    nu, beta1 = fss["nu"], fss["beta1"]
    fig, ax = plt.subplots(figsize=(10.5, 6.4))
    ys = []
    for c in sorted(classes, key=lambda c: (c["shape"], kind_rank(c["kind"]), c["mu_p"])):
        x = (c["alpha_eff_mean"] - a) * c["size"] ** (1 / nu) if c["size"] > 0 else math.nan
        y, e = c["fss_y_mean"], c["fss_y_std"]
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        st = style.marker(c["shape"], c["kind"], c["mu_p"], ms=6)
        ax.errorbar([x], [y], yerr=[e] if math.isfinite(e) else None, elinewidth=0.7, capsize=1.5,
                    ecolor=st["color"], **st)
        ys.append(y)
    curve = fss.get("curve")
    if curve:
        ax.plot(curve["A"], curve["F"], "k--", lw=1.4, zorder=5)
    if ys and min(ys) > 0:
        ax.set_yscale("log")
        plain_log_ticks(ax.yaxis)
    else:
        ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6, ls=":")
    ax.grid(alpha=0.3, which="both", lw=0.4)
    ax.set_xlabel(r"$\mathcal{A} = (\alpha_{\mathrm{eff}} - \alpha_{c\infty})\,(R_i/d)^{1/\nu}$")
    ax.set_ylabel(r"$\tilde{\mathcal{R}}\,(R_i/d)^{\beta_1/\nu}$")
    if fss.get("fitted"):
        u = fss.get("uncertainty")
        how = f"fitted: {a:.3g} ± {u:.2g}" if u is not None else f"fitted: {a:.3g}"
    else:
        how = f"given: {a:.3g}"
    ax.set_title(f"Finite-size scaling, $\\nu$ = {nu:g}, $\\beta_1$ = {beta1:g}, $\\alpha_{{c\\infty}}$ {how}\n"
                 f"(class means of run groups; the fit used {fss.get('n_points', 0)} of "
                 f"{fss.get('n_points_total', 0)} (run, class) points, those with y > 0)", fontsize=10)
    shape_rank = {s: i for i, (s, _) in enumerate(PAPER_SHAPES)}
    items = sorted({(c["shape"], c["kind"]) for c in classes},
                   key=lambda t: (shape_rank.get(t[0], 99), t[0], kind_rank(t[1])))
    extra = [(Line2D([], [], color="k", ls="--", lw=1.4), r"fitted $\mathcal{F}_r$")] if curve else []
    fig.subplots_adjust(left=0.08, right=0.69, bottom=0.1, top=0.93)
    legends(ax, style, items, sorted({c["mu_p"] for c in classes}), outside=True, extra=extra)
    save_figure(fig, out_dir, "fig10_fss", written)


# ------------------------------------------------------------------------------------------------- main


def lube_rn(alpha):
    """Lube et al. (2004), axisymmetric columns: Rn = 1.24 alpha below alpha = 1.7, 1.6 alpha^(1/2) above."""
    alpha = np.asarray(alpha, dtype=float)
    return np.where(alpha < 1.7, 1.24 * alpha, 1.6 * np.sqrt(alpha))


def lube_check(out_dir, classes, style, written, no_figures):
    """The classic check: circular columns' Rn against alpha beside Lube et al. (2004)."""
    circle = sorted((c for c in classes if c["shape"] == "circle" and math.isfinite(c["Rn_mean"])),
                    key=lambda c: (c["mu_p"], c["alpha"]))
    if not circle:
        return None
    points = [{"id": c["ids"], "mu_p": c["mu_p"], "H": c["H"], "alpha": c["alpha"], "Rn": c["Rn_mean"],
               "Rn_std": c["Rn_std"], "Rn_lube": float(lube_rn(c["alpha"])),
               "ratio": c["Rn_mean"] / float(lube_rn(c["alpha"]))} for c in circle]
    ratios = np.array([p["ratio"] for p in points])
    result = {"law": "Lube et al. (2004): Rn = 1.24 alpha (alpha < 1.7), 1.6 alpha^(1/2) (alpha > 1.7)",
              "points": points, "ratio_mean": float(ratios.mean()), "ratio_min": float(ratios.min()),
              "ratio_max": float(ratios.max())}
    atomic_write_text(os.path.join(out_dir, "lube.json"), json.dumps(jsonable(result), indent=1) + "\n")
    written.append("lube.json")
    if not no_figures:
        fig, ax = plt.subplots(figsize=(5.6, 4.4))
        a = np.geomspace(max(0.1, min(p["alpha"] for p in points) / 1.5), max(p["alpha"] for p in points) * 1.5, 200)
        ax.plot(a, lube_rn(a), "k--", lw=1, label="Lube et al. (2004)")
        for mu in sorted({p["mu_p"] for p in points}):
            sel = [p for p in points if p["mu_p"] == mu]
            ax.errorbar([p["alpha"] for p in sel], [p["Rn"] for p in sel], yerr=[p["Rn_std"] for p in sel],
                        fmt="h", color=style.colour(mu), mec="k", capsize=2,
                        label=f"circle, $\\mu_p$ = {mu:g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"initial aspect ratio $\alpha = H_i/R_i$")
        ax.set_ylabel(r"$\mathcal{R} = (R_\infty - R_i)/R_i$")
        ax.set_title(f"circular columns against Lube et al. (2004): Rn / law {ratios.min():.2f} to {ratios.max():.2f}",
                     fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(True, which="both", alpha=0.3)
        save_figure(fig, out_dir, "figL_circle_lube", written)
    return result


def parse_args(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs_tsv", metavar="RUNS_TSV")
    p.add_argument("--out", required=True, metavar="OUT_DIR")
    p.add_argument("--alpha-c-inf", type=float, default=None, help="use this alpha_c_inf instead of fitting it")
    p.add_argument("--no-figures", action="store_true", help="write the CSV and JSON files only")
    p.add_argument("--heights", default=None, help="H1,H2,H3,H4 [m]: the heights of panels (a)-(d) of Figs. 2-5")
    p.add_argument("--fig7-run", nargs="+", default=[], metavar="ID", help="the run of Fig. 7, one per cross-section")
    p.add_argument("--fig8-run", nargs="+", default=[], metavar="ID", help="the run of Fig. 8, one per cross-section")
    p.add_argument("--skip-missing", action="store_true",
                   help="warn about and leave out a run whose runout.json is missing or unreadable (default: exit 2)")
    p.add_argument("--bootstrap", type=int, default=40, metavar="N",
                   help="bootstrap resamples over runs for alpha_c_inf's uncertainty (default 40; 0: none)")
    p.add_argument("--nu", type=float, default=NU, help=argparse.SUPPRESS)
    p.add_argument("--beta1", type=float, default=BETA1, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    heights = None
    if args.heights:
        try:
            heights = [float(x) for x in args.heights.split(",") if x.strip()]
        except ValueError:
            raise InputError(f"--heights {args.heights}: expected comma-separated heights in metres")
        if not 1 <= len(heights) <= 4:
            raise InputError(f"--heights {args.heights}: give one to four heights")
    if args.alpha_c_inf is not None and not math.isfinite(args.alpha_c_inf):
        raise InputError("--alpha-c-inf: not a finite number")
    return args, heights


def main(argv):
    try:
        args, heights = parse_args(argv)
        return report(args, heights)
    except InputError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"{PROG}: error: {err.filename or ''}: {err.strerror or err}", file=sys.stderr)
        return 2
    except Exception as err:  # noqa: BLE001 -- one line, not a traceback, unless asked for
        if os.environ.get("REPORT_TRACEBACK"):
            raise
        print(f"{PROG}: internal error: {type(err).__name__}: {err} (REPORT_TRACEBACK=1 shows where)",
              file=sys.stderr)
        return 1


def report(args, heights):
    entries = read_runs_tsv(args.runs_tsv)
    out_dir = args.out
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as err:
        raise InputError(f"{out_dir}: cannot create the output folder: {err.strerror or err}")
    missing, incomplete, runs, all_rows, malformed = [], [], [], [], []
    for e in entries:
        data, why = load_run(e)
        if data is None:
            if not args.skip_missing:
                raise InputError(why + " (pass --skip-missing to leave such runs out)")
            missing.append({"id": e["id"], "reason": why})
            continue
        word, shape = shape_of(data["cross_section"])
        rows = direction_rows(e, data, word, shape, args.alpha_c_inf, args.nu, args.beta1)
        run = {"entry": e, "data": data, "shape_word": word, "shape": shape, "rows": rows}
        # Runs of one group differ only in their seed: the same series and other overrides, and (a guard
        # for tables whose overrides do not say everything) the same column, grains and frictions.
        e["group_key"] = e["group_key"] + tuple(fmt(fnum(x)) for x in (
            data.get("height"), data.get("grain_size"), data.get("mu_p"), data.get("mu_w"),
            data["cross_section"].get("area"))) + (shape,)
        if data["_dropped"]:
            malformed.append(f"{data['_path']}: malformed {', '.join(data['_dropped'])}, left out of the figures")
        all_rows.extend(rows)
        if not data.get("complete"):
            incomplete.append({"id": e["id"], "reason": f"{data['_path']}: complete = false"})
            continue
        if not rows:
            incomplete.append({"id": e["id"], "reason": f"{data['_path']}: no measured direction"})
            continue
        runs.append(run)
    if not runs:
        raise InputError(f"{args.runs_tsv}: no usable run (complete runout.json with directions) among "
                         f"{len(entries)} listed")
    fss = run_fss(runs, args.alpha_c_inf, args.nu, args.beta1, args.bootstrap)
    a = fss["alpha_c_inf"]
    if a is not None and args.alpha_c_inf is None:
        for row in all_rows:
            if row["size"] > 0:
                row["fss_x"] = (row["alpha_eff"] - a) * row["size"] ** (1 / args.nu)
    classes = build_classes(runs)
    written, notes = [], list(malformed)
    write_csv(os.path.join(out_dir, "runout_directions.csv"), DIR_COLUMNS, all_rows)
    written.append("runout_directions.csv")
    write_csv(os.path.join(out_dir, "runout_classes.csv"), CLASS_COLUMNS, classes)
    written.append("runout_classes.csv")
    atomic_write_text(os.path.join(out_dir, "fss.json"), json.dumps(jsonable(fss), indent=1) + "\n")
    written.append("fss.json")

    by_shape = {}
    for r in runs:
        by_shape.setdefault(r["shape"], []).append(r)
    order = [s for s, _ in PAPER_SHAPES if s in by_shape] + sorted(s for s in by_shape if s not in dict(PAPER_SHAPES))
    by_shape = {s: by_shape[s] for s in order}
    runs_by_id = {r["entry"]["id"]: r for r in runs}
    chosen7 = resolve_chosen(args.fig7_run, runs_by_id, "--fig7-run")
    chosen8 = resolve_chosen(args.fig8_run, runs_by_id, "--fig8-run")
    if not args.no_figures:
        style = Style()
        numbers = dict(PAPER_SHAPES)
        for shape in order:
            stem = f"fig{numbers[shape]}_{shape}" if shape in numbers else f"figS_{shape}"
            fig_shape(out_dir, stem, shape, by_shape[shape], classes, style, heights, written, notes)
        fig_fronts(out_dir, by_shape, style, heights, written, notes)
        fig_polar_time(out_dir, by_shape, chosen7, written, notes)
        fig_deposits(out_dir, by_shape, chosen8, written, notes)
        fig_rtilde(out_dir, order, classes, style, written)
        fig_fss(out_dir, classes, fss, style, written, notes)
    lube = lube_check(out_dir, classes, Style(), written, args.no_figures)

    rn_ranges = {}
    for shape in order:
        for kind in sorted({row["kind"] for r in by_shape[shape] for row in r["rows"]}, key=kind_rank):
            v = np.array([row["Rn"] for r in by_shape[shape] for row in r["rows"] if row["kind"] == kind])
            v = v[np.isfinite(v)]
            rn_ranges.setdefault(shape, {})[kind] = [float(v.min()), float(v.max()), int(v.size)] if v.size else None
    rep = {
        "runs_tsv": os.path.abspath(args.runs_tsv), "out_dir": os.path.abspath(out_dir),
        "runs_listed": len(entries), "runs_used": len(runs), "runs_missing": missing, "runs_incomplete": incomplete,
        "series": sorted({r["entry"]["series"] for r in runs}),
        "cross_sections": {s: len(v) for s, v in by_shape.items()},
        "run_groups": len({r["entry"]["group_key"] for r in runs}),
        "direction_rows": len(all_rows), "class_rows": len(classes),
        "alpha_c_inf": a, "alpha_c_inf_fitted": fss["fitted"], "alpha_c_inf_uncertainty": fss["uncertainty"],
        "Rn_range": rn_ranges, "notes": notes, "csv_incomplete_runs": "included with complete = false",
        "files": written + ["report.json"],
    }
    atomic_write_text(os.path.join(out_dir, "report.json"), json.dumps(jsonable(rep), indent=1) + "\n")

    for m in missing + incomplete:
        print(f"{PROG}: warning: left out run {m['id']}: {m['reason']}", file=sys.stderr)
    for n in notes:
        print(f"{PROG}: note: {n}")
    print(f"{PROG}: {len(runs)} of {len(entries)} runs used ({len(rep['series'])} series, "
          f"{rep['run_groups']} run groups; cross-sections: "
          + ", ".join(f"{s} {n}" for s, n in rep["cross_sections"].items()) + ")")
    print(f"{PROG}: wrote {len(written) + 1} files to {out_dir}: " + " ".join(written + ["report.json"]))
    if a is None:
        print(f"{PROG}: FSS: alpha_c_inf not available: {fss.get('note')}")
    elif fss["fitted"]:
        iv = fss["interval"]
        print(f"{PROG}: FSS: alpha_c_inf fitted = {a:.4g} ± {fss['uncertainty']:.2g} (interval {iv[0]:.4g} .. "
              f"{iv[1]:.4g}; scatter of ln y {fss['scatter_min']:.3g} over {fss['n_points_predicted']} of "
              f"{fss['n_points']} points; nu = {args.nu:g}, beta1 = {args.beta1:g})"
              + (f"; note: {fss['note']}" if fss.get("note") else ""))
    else:
        print(f"{PROG}: FSS: alpha_c_inf given = {a:g}; scatter of ln y "
              + (f"{fss['scatter_min']:.3g}" if fss.get("scatter_min") is not None else "n/a"))
    if lube:
        print(f"{PROG}: circular columns against Lube et al. (2004): Rn / law {lube['ratio_min']:.3g} to "
              f"{lube['ratio_max']:.3g} (mean {lube['ratio_mean']:.3g}) over {len(lube['points'])} points (lube.json)")
    for shape, kinds in rn_ranges.items():
        parts = [f"{KIND_SHORT.get(k, k)} {v[0]:.3g}..{v[1]:.3g}" for k, v in kinds.items() if v]
        print(f"{PROG}: Rn range, {shape}: " + "; ".join(parts))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
