#!/usr/bin/python3
"""The accuracy-cost study: the square column released to rest at a reference
setting and at one knob changed at a time, each as a small seed ensemble, so
that a change of the run-out is compared with the run-to-run scatter.

  /usr/bin/python3 bench/accuracy/study.py run --scale cpu [--knobs stiffness,safety] [--seeds 3]
        [--only SETTINGS] [--jobs 2] [--threads 1] [--talus BIN] [--out DIR] [--stop-after S] [--dry-run]
  /usr/bin/python3 bench/accuracy/study.py report DIR      # DIR/report.md, DIR/error_vs_time.png
  /usr/bin/python3 bench/accuracy/study.py stability --scale cpu [--seeds 3] [--probe 0.05] [--out DIR]
        [--findings FILE]   # which settings the watchdog stops (DIR/stability.json, and into FILE)

Scales (both the paper's square column, configs/paper/square_5cm.toml):
  cpu  side 2 cm, H = 2 cm, cells of d = 4 mm (about 100 grains): 2 CPU cores
  gpu  side 5 cm, H = 10 cm, cells of d = 2 mm (about 25 000 grains): the paper's
The reference is the paper-equivalent setting at the scale's d:
Kn / (rho g d^2) = 1e6, Kt = Kn / 2, dt = 0.035 sqrt(m_min / Kn) (the automatic
rule), e = 0.2, r = 0.1 d, the default listing margin. Each knob's values are
in KNOBS below. Every run is `talus run` then `talus analyze` in
DIR/<setting>/seed<k>/; its wall time, steps and state are in study.json
there. A second call skips finished runs and resumes stopped ones (runs cut
by --stop-after) from their checkpoints.

`stability` runs every setting's seeds for the first PROBE seconds of the
collapse (simulation.max_duration) and records which of them talus stops as
unstable (exit 4: the watchdog's energy-from-nowhere, overlap or non-finite
check; io/watchdog.hpp). A setting stopped so is no cheaper setting, whatever
its run-out; one that passes the probe may still go unstable later. The
counts go into DIR/stability.json, into the findings.toml that `report` writes
beside it, and, with --findings, into an existing findings.toml.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

TOP = Path(__file__).resolve().parents[2]
SCENE = TOP / "configs/paper/square_5cm.toml"
RHO, G = 2650.0, 9.81

SCALES = {
    "cpu": {"side": 0.02, "height": 0.02, "d": 0.004},
    "gpu": {"side": 0.05, "height": 0.10, "d": 0.002},
}

# knob -> list of (setting name, changes from the reference)
KNOBS = {
    "stiffness": [(f"kn_ratio_{r:g}", {"kn_ratio": r}) for r in (1e5, 1e4, 1e3)],
    "safety": [(f"safety_{s:g}", {"safety": s}) for s in (0.07, 0.15)],
    "dt_rule": [("dt_mean_grain", {"dt_rule": "mean"}), ("dt_p5_grain", {"dt_rule": "percentile"})],
    "restitution": [(f"restitution_{e:g}", {"restitution": e}) for e in (0.1, 0.4)],
    "sphero_radius": [(f"sphero_{f:g}d", {"sphero": f}) for f in (0.05, 0.15)],
    "margin": [(f"skin_{f:g}d", {"skin": f}) for f in (0.05, 0.2)],
    "resolution": [("d_x0.75", {"d_factor": 0.75}), ("d_x1.25", {"d_factor": 1.25})],
}
REFERENCE = {"kn_ratio": 1e6, "safety": 0.035, "dt_rule": "min", "restitution": 0.2, "sphero": 0.1, "skin": None,
             "d_factor": 1.0}


def overrides(scale, setting, seed):
    """The --set assignments of one run."""
    s = dict(REFERENCE, **setting)
    sc = SCALES[scale]
    d = sc["d"] * s["d_factor"]
    kn = s["kn_ratio"] * RHO * G * d * d
    sets = [f"generators.column.side={sc['side']}", f"generators.column.height={sc['height']}",
            f"generators.column.cell_size={d:.6g}", f"generators.column.sphero_radius={s['sphero'] * d:.6g}",
            f"simulation.seed={seed}", "output.frame_interval=0.02", "output.checkpoint_interval=0.1",
            "output.surfaces=none"]
    for m in ("grain", "base"):
        sets += [f"materials.{m}.normal_stiffness={kn:.6g}", f"materials.{m}.tangential_stiffness={kn / 2:.6g}",
                 f"materials.{m}.restitution={s['restitution']:g}"]
    sets.append(f"simulation.safety_factor={s['safety']:g}")
    if s["skin"] is not None:
        sets.append(f"simulation.skin={s['skin'] * d:.6g}")
    return sets, s


def talus_json(talus, args):
    out = subprocess.run([talus] + args, capture_output=True, text=True, env=dict(os.environ, OMP_PROC_BIND="false"))
    if out.returncode != 0:
        raise RuntimeError(f"talus {' '.join(args[:2])}: {out.stdout}{out.stderr}")
    return json.loads(out.stdout)


def run_one(talus, scale, name, setting, seed, out, threads, stop_after, dry_run):
    run_dir = out / name / f"seed{seed}"
    record_path = run_dir / "study.json"
    record = json.loads(record_path.read_text()) if record_path.exists() else {}
    if record.get("state") == "analysed":
        return f"{name} seed {seed}: done"
    sets, resolved = overrides(scale, setting, seed)
    if resolved["dt_rule"] != "min":
        # dt = safety sqrt(m / Kn) with m the mean or the 5th percentile of the grain masses (simulation.dt_mass).
        sets.append(f"simulation.dt_mass={resolved['dt_rule']}")
    set_args = sum((["--set", s] for s in sets), [])
    base = [talus, "run", str(SCENE)] + set_args + ["--threads", str(threads)]
    if stop_after:
        base += ["--stop-after", str(stop_after)]
    checkpoint = run_dir / "checkpoint.bin"
    command = base + (["--resume", str(checkpoint)] if checkpoint.exists() else ["--out", str(run_dir)])
    if dry_run:
        return " ".join(command)
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    with open(out / name / f"seed{seed}.log", "a") as log:
        rc = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT,
                            env=dict(os.environ, OMP_PROC_BIND="false")).returncode
    wall = record.get("wall_seconds", 0.0) + time.monotonic() - t0
    record.update({"setting": name, "seed": seed, "scale": scale, "overrides": sets, "wall_seconds": wall,
                   "threads": threads})
    if rc == 75:
        record["state"] = "stopped"
    elif rc != 0:
        record["state"] = f"failed (talus run exit {rc}, {out / name}/seed{seed}.log)"
    else:
        info = talus_json(talus, ["inspect", str(SCENE)] + set_args + ["--json"])
        record.update({"dt": info["dt"], "grains": info["grains"]})
        a = subprocess.run([talus, "analyze", str(run_dir), "--no-plots"], capture_output=True, text=True)
        record["state"] = "analysed" if a.returncode == 0 else f"failed (talus analyze: {a.stderr.strip()})"
    record_path.write_text(json.dumps(record, indent=1))
    return f"{name} seed {seed}: {record['state']} after {wall:.0f} s"


def cmd_run(a):
    talus = a.talus or str(TOP / "build/openmp/app/talus")
    out = Path(a.out or f"runs/accuracy_{a.scale}")
    knobs = a.knobs.split(",") if a.knobs else list(KNOBS)
    unknown = [k for k in knobs if k not in KNOBS]
    if unknown:
        sys.exit(f"study.py: unknown knob {', '.join(unknown)}; the knobs: {', '.join(KNOBS)}")
    settings = [("reference", {})] + [s for k in knobs for s in KNOBS[k]]
    if a.only:
        settings = [s for s in settings if s[0] in a.only.split(",")]
    jobs = [(name, setting, seed) for name, setting in settings for seed in range(1, a.seeds + 1)]
    print(f"{len(jobs)} runs ({len(settings)} settings x {a.seeds} seeds) into {out}, {a.jobs} at a time", flush=True)
    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = [pool.submit(run_one, talus, a.scale, n, s, k, out, a.threads, a.stop_after, a.dry_run)
                   for n, s, k in jobs]
        for i, f in enumerate(futures):
            print(f"[{i + 1}/{len(jobs)}] {f.result()}", flush=True)


EXIT_UNSTABLE = 4  # talus run: the watchdog stopped the run (app/commands.hpp)


def probe_one(talus, scale, name, setting, seed, out, probe, threads):
    """One setting and seed run for the first `probe` seconds: (stopped by the watchdog, its message)."""
    sets, resolved = overrides(scale, setting, seed)
    if resolved["dt_rule"] != "min":
        sets.append(f"simulation.dt_mass={resolved['dt_rule']}")
    sets += [f"simulation.max_duration={probe:g}", "output.checkpoint_interval=0", f"output.frame_interval={probe:g}"]
    run_dir = out / "probes" / name / f"seed{seed}"
    command = [talus, "run", str(SCENE)] + sum((["--set", s] for s in sets), []) + \
              ["--threads", str(threads), "--out", str(run_dir), "--force"]
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    p = subprocess.run(command, capture_output=True, text=True, env=dict(os.environ, OMP_PROC_BIND="false"))
    if p.returncode not in (0, EXIT_UNSTABLE):
        sys.exit(f"study.py: {name} seed {seed}: talus run exit {p.returncode}:\n{p.stderr[-2000:]}")
    message = next((l.strip() for l in p.stderr.splitlines() if "went unstable" in l), "")
    return p.returncode == EXIT_UNSTABLE, message


def stability_keys(entry):
    """The findings.toml keys of one setting's probe (io/accuracy_findings.hpp)."""
    return [f"probed_seeds = {entry['probed']}", f"stopped_seeds = {entry['stopped']}",
            f"probe_duration = {entry['probe']:g}"]


def merge_stability(findings, stability):
    """Puts each probed setting's counts into an existing findings.toml, after its name line."""
    lines, out, section = findings.read_text().splitlines(), [], None
    for line in lines:
        if any(line.startswith(k + " =") for k in ("probed_seeds", "stopped_seeds", "probe_duration")):
            continue  # an earlier merge's
        out.append(line)
        if line == "[reference]":
            section = "reference"
        elif line.startswith("name = "):
            section = line.split('"')[1]
        else:
            continue
        if section in stability:
            out += stability_keys(stability[section])
    findings.write_text("\n".join(out) + "\n")


def cmd_stability(a):
    talus = a.talus or str(TOP / "build/openmp/app/talus")
    out = Path(a.out or f"runs/accuracy_{a.scale}")
    settings = [("reference", {})] + [s for k in KNOBS for s in KNOBS[k]]
    jobs = [(name, setting, seed) for name, setting in settings for seed in range(1, a.seeds + 1)]
    print(f"{len(jobs)} probes of {a.probe:g} s into {out / 'probes'}, {a.jobs} at a time", flush=True)
    stability = {}
    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = [(n, k, pool.submit(probe_one, talus, a.scale, n, s, k, out, a.probe, a.threads))
                   for n, s, k in jobs]
        for i, (name, seed, f) in enumerate(futures):
            stopped, message = f.result()
            e = stability.setdefault(name, {"probed": 0, "stopped": 0, "probe": a.probe, "messages": {}})
            e["probed"] += 1
            if stopped:
                e["stopped"] += 1
                e["messages"][str(seed)] = message
            print(f"[{i + 1}/{len(jobs)}] {name} seed {seed}: " + ("unstable: " + message if stopped else "stable"),
                  flush=True)
    (out / "stability.json").write_text(json.dumps(stability, indent=1))
    print("\n| setting | seeds stopped by the watchdog within the probe |\n|---|---|")
    for name, e in stability.items():
        print(f"| {name} | {e['stopped']} of {e['probed']} |")
    if a.findings:
        merge_stability(Path(a.findings), stability)
        print(f"wrote {out / 'stability.json'}, merged into {a.findings}")


def direction_means(runout):
    """Mean R_inf of the edge and of the vertex directions, and the deposit's height."""
    by_kind = {}
    for d in runout["directions"]:
        by_kind.setdefault(d["kind"], []).append(d["R_inf"])
    means = {k: sum(v) / len(v) for k, v in by_kind.items()}
    means["height"] = max(h for h in runout["height_map"]["top"] if h is not None)  # None: no grain over the cell
    return means


def mean_std(values):
    m = sum(values) / len(values)
    s = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else float("nan")
    return m, s


def toml_value(v):
    return f'"{v}"' if isinstance(v, str) else f"{v:.6g}"


def write_findings(out, rows, ref_by_seed, scatter):
    """findings.toml: what talus inspect tells of a scene's next cheaper and dearer setting (io/accuracy_findings.hpp)."""
    scale = json.loads(next(out.glob("reference/seed*/study.json")).read_text()).get("scale", "cpu")
    knob_of = {name: (knob, change) for knob, settings in KNOBS.items() for name, change in settings}
    def summary(ms):
        return {"seeds": len(ms), "steps": mean_std([m["steps"] for m in ms])[0],
                "core_seconds": mean_std([m["wall"] for m in ms])[0]}
    text = ["# The accuracy-cost study's findings, written by bench/accuracy/study.py report; talus inspect",
            "# reads them (io/accuracy_findings.hpp). Changes are paired with the reference's seed, in %.",
            f'scale = "{scale}"', f"column_side = {SCALES[scale]['side']:g}", f"column_height = {SCALES[scale]['height']:g}",
            f"cell_size = {SCALES[scale]['d']:g}",
            f"scatter_edge = {scatter['edge']:.3g}", f"scatter_vertex = {scatter['vertex']:.3g}",
            f"scatter_height = {scatter['height']:.3g}", "", "[reference]"]
    text += [f"{k} = {toml_value(v)}" for k, v in REFERENCE.items() if v is not None]
    text += [f"{k} = {toml_value(v)}" for k, v in summary(rows["reference"]).items()]
    for name in sorted(n for n in rows if n != "reference" and n in knob_of):
        knob, change = knob_of[name]
        (parameter, value), = change.items()
        ms = rows[name]
        text += ["", "[[settings]]", f'name = "{name}"', f'knob = "{knob}"', f'parameter = "{parameter}"',
                 f"value = {toml_value(value)}"]
        text += [f"{k} = {toml_value(v)}" for k, v in summary(ms).items()]
        for q in ("edge", "vertex", "height"):
            paired = [100 * (m[q] - ref_by_seed[m["seed"]][q]) / ref_by_seed[m["seed"]][q]
                      for m in ms if m["seed"] in ref_by_seed]
            change_mean, spread = mean_std(paired) if paired else (float("nan"), float("nan"))
            text += [f"{q}_change = {change_mean:.3g}", f"{q}_spread = {spread:.3g}"]
    (out / "findings.toml").write_text("\n".join(text) + "\n")
    if (out / "stability.json").exists():
        merge_stability(out / "findings.toml", json.loads((out / "stability.json").read_text()))


def cmd_report(a):
    out = Path(a.dir)
    rows = {}
    for record_path in sorted(out.glob("*/seed*/study.json")):
        r = json.loads(record_path.read_text())
        if r.get("state") != "analysed":
            continue
        m = direction_means(json.loads((record_path.parent / "runout.json").read_text()))
        final_time = json.loads((record_path.parent / "runout.json").read_text())["final_time"]
        m.update({"wall": r["wall_seconds"] * r.get("threads", 1), "steps": final_time / r["dt"], "seed": r["seed"]})
        rows.setdefault(r["setting"], []).append(m)
    if "reference" not in rows:
        sys.exit(f"study.py: no analysed reference run in {out}")
    quantities = ["edge", "vertex", "height"]
    ref = {q: mean_std([m[q] for m in rows["reference"]]) for q in quantities}
    ref_by_seed = {m["seed"]: m for m in rows["reference"]}
    lines = [f"# Accuracy-cost study: {out}", "",
             "Each seed is one packing, the same in every setting: a change is the mean over seeds of the change "
             "from the reference run of the same seed, +- its standard deviation over seeds. Core-seconds: wall "
             "time x threads.", "",
             "| setting | seeds | steps | core-s to rest | R_inf edge | change | R_inf vertex | change | height | change |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    points = []
    for name in ["reference"] + sorted(n for n in rows if n != "reference"):
        ms = rows[name]
        cells = [name, str(len(ms)), f"{mean_std([m['steps'] for m in ms])[0]:.3g}",
                 f"{mean_std([m['wall'] for m in ms])[0]:.0f}"]
        worst = 0.0
        for q in quantities:
            mean = mean_std([m[q] for m in ms])[0]
            paired = [100 * (m[q] - ref_by_seed[m["seed"]][q]) / ref_by_seed[m["seed"]][q]
                      for m in ms if m["seed"] in ref_by_seed]
            change, spread = mean_std(paired) if paired else (float("nan"), float("nan"))
            cells += [f"{mean * 100:.2f} cm",
                      "-" if name == "reference" else f"{change:+.1f} +- {spread:.1f} %"]
            if q != "height" and paired:
                worst = max(worst, abs(change))
        lines.append("| " + " | ".join(cells) + " |")
        if name != "reference":
            points.append((name, mean_std([m["wall"] for m in ms])[0], worst))
    scatter = {q: 100 * ref[q][1] / ref[q][0] for q in quantities}
    lines += ["", "Scatter of the reference over seeds (std / mean: what one run of a setting may differ by): " +
              ", ".join(f"{q} {scatter[q]:.1f} %" for q in quantities), ""]
    if (out / "stability.json").exists():
        stability = json.loads((out / "stability.json").read_text())
        lines += ["Stability (`study.py stability`): seeds the watchdog stopped within the probe's first seconds "
                  "of the collapse; a setting with any is no cheaper setting.", "",
                  "| setting | stopped | probe |", "|---|---|---|"]
        lines += [f"| {n} | {e['stopped']} of {e['probed']} | {e['probe']:g} s |" for n, e in stability.items()]
        lines.append("")
    (out / "report.md").write_text("\n".join(lines) + "\n")
    write_findings(out, rows, ref_by_seed, scatter)
    print("\n".join(lines))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("no matplotlib: report.md only (the plot needs Debian's python3-matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ref_wall = mean_std([m["wall"] for m in rows["reference"]])[0]
    ax.axhspan(0, max(scatter["edge"], scatter["vertex"]), color="0.85", label="reference scatter over seeds")
    for name, wall, worst in points:
        ax.plot(wall, worst, "o")
        ax.annotate(name, (wall, worst), textcoords="offset points", xytext=(4, 3), fontsize=8)
    ax.axvline(ref_wall, color="k", lw=0.8, ls="--", label="reference")
    ax.set_xscale("log")
    ax.set_xlabel("core-seconds to rest (mean over seeds)")
    ax.set_ylabel("largest |paired change| of R_inf (edge, vertex), %")
    ax.legend(fontsize=8)
    ax.set_title(f"Accuracy against cost: {out.name}")
    fig.tight_layout()
    fig.savefig(out / "error_vs_time.png", dpi=130)
    print(f"wrote {out / 'report.md'}, {out / 'error_vs_time.png'}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run (or go on with) the study's runs")
    r.add_argument("--scale", choices=SCALES, default="cpu")
    r.add_argument("--knobs", help="comma-separated, of: " + ", ".join(KNOBS) + " (default all)")
    r.add_argument("--only", help="comma-separated setting names (reference, kn_ratio_1000, ...): these alone")
    r.add_argument("--seeds", type=int, default=3)
    r.add_argument("--jobs", type=int, default=2, help="runs at a time")
    r.add_argument("--threads", type=int, default=1, help="threads per run")
    r.add_argument("--talus", help="the talus binary (default build/openmp/app/talus)")
    r.add_argument("--out", help="study directory (default runs/accuracy_<scale>)")
    r.add_argument("--stop-after", type=float, help="wall seconds per run piece (resumed by the next call)")
    r.add_argument("--dry-run", action="store_true", help="print the talus commands only")
    r.set_defaults(func=cmd_run)
    rep = sub.add_parser("report", help="tables and the error-against-time plot of a study directory")
    rep.add_argument("dir")
    rep.set_defaults(func=cmd_report)
    st = sub.add_parser("stability", help="which settings the watchdog stops in the collapse's first seconds")
    st.add_argument("--scale", choices=SCALES, default="cpu")
    st.add_argument("--seeds", type=int, default=3)
    st.add_argument("--probe", type=float, default=0.05, help="simulated seconds of each probe (default 0.05)")
    st.add_argument("--jobs", type=int, default=2, help="probes at a time")
    st.add_argument("--threads", type=int, default=1, help="threads per probe")
    st.add_argument("--talus", help="the talus binary (default build/openmp/app/talus)")
    st.add_argument("--out", help="study directory (default runs/accuracy_<scale>)")
    st.add_argument("--findings", help="an existing findings.toml to put the counts into")
    st.set_defaults(func=cmd_stability)
    a = p.parse_args()
    a.func(a)


if __name__ == "__main__":
    main()
