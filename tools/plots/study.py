#!/usr/bin/python3
"""Plots of the plugging study in the reference study's forms (Lee et al. 2022, docs/study.md).

  Fig. 12 form: Q/Q0 against passed volume over fracture volume   -> study-loss-rate.png
  Fig. 13 form: cumulative loss against dimensionless time t* = t Q0 / V_f
                                                                   -> study-cumulative-loss.png
several runs overlaid, with each run's first bridge (triangle) and plug (circle) marked; or, with
--ensemble, one line per ensemble (the members' median) inside the band of its members (their
range), each member's curve interpolated on a common V/V_f or t* grid up to where every member
reaches.

Usage:
  /usr/bin/python3 tools/plots/study.py RUN_DIR [RUN_DIR ...] [--sweep SWEEP_DIR] [--labels A B ...]
                                        [--out docs/img] [--fracture-volume M3] [--prefix study]
  /usr/bin/python3 tools/plots/study.py --ensemble ENSEMBLE_DIR [ENSEMBLE_DIR ...] [--out D] [--prefix P]
                                        (a tools/ensemble folder, or a tools/sweep folder of
                                        ensembles: members in .../seed=N, grouped by their parent)
  /usr/bin/python3 tools/plots/study.py --demo out/study-demo     (synthetic runs, then plots)

A run folder holds the loss monitor's CSV (`*_loss.csv`; else any CSV with a q_out_m3_s
column) and the run summary (`*_summary.json`, the monitor's numbers under "study" or at the
top level). Columns are those of study::LossMonitor::csv_header() (t_s, q_out_m3_s, q0_m3_s,
q_ratio, dp_pa, conductance_ratio, passed_volume_m3, passed_ratio, t_dimensionless,
n_wellbore, n_fracture, n_lost, n_bridges, plug_front_m, bridge_wall_force_N, plugged). Missing
ones are derived
when they can be: Q0 from the summary, else the last Q before a grain reached the fracture
(the peak Q when the CSV has no grain counts);
passed volume by the trapezoid rule over Q(t); V_f from the summary or --fracture-volume. Q/Q0
and t* are recomputed with the run's final Q0, so rows written before Q0 froze agree.
"""
import argparse
import csv
import glob
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

LOSS_COLUMNS = ["t_s", "q_out_m3_s", "q0_m3_s", "q_ratio", "dp_pa", "conductance_ratio",
                "passed_volume_m3", "passed_ratio", "t_dimensionless", "n_wellbore", "n_fracture",
                "n_lost", "n_bridges", "plug_front_m", "bridge_wall_force_N", "plugged"]


def _float(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def read_csv(path):
    """Columns of a CSV as float arrays (non-numbers → NaN)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    return {k.strip(): np.array([_float(r.get(k)) for r in rows]) for k in rows[0] if k}


def find_loss_csv(folder):
    for pattern in ("*_loss.csv", "*_study.csv"):
        found = sorted(glob.glob(os.path.join(folder, pattern)))
        if found:
            return found[0]
    for path in sorted(glob.glob(os.path.join(folder, "*.csv"))):
        with open(path) as f:
            head = f.readline()
        if "q_out_m3_s" in head.split(",") or "q_ratio" in head.split(","):
            return path
    return None


def find_summary(folder):
    found = sorted(glob.glob(os.path.join(folder, "*_summary.json")))
    if not found:
        return {}
    with open(max(found, key=os.path.getmtime)) as f:
        return json.load(f)


def study_part(summary):
    s = summary.get("study")
    return s if isinstance(s, dict) else summary


def _num(d, key):
    v = d.get(key) if isinstance(d, dict) else None
    return _float(v) if v is not None else math.nan


def _trapezoid(t, q):
    v = np.zeros_like(q)
    if len(q) > 1:
        v[1:] = np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(t))
    return v


def load_run(folder, label=None, fracture_volume=math.nan):
    """A run's loss history with every derived quantity it allows; None without a loss CSV."""
    path = find_loss_csv(folder)
    if path is None:
        print(f"skip {folder}: no loss CSV (*_loss.csv)", file=sys.stderr)
        return None
    c = read_csv(path)
    summary = find_summary(folder)
    st = study_part(summary)
    t = c.get("t_s", c.get("time_s"))
    if t is None:
        print(f"skip {folder}: {os.path.basename(path)} has no t_s column", file=sys.stderr)
        return None
    run = {"folder": folder, "label": label or os.path.basename(os.path.normpath(folder)),
           "csv": path, "summary": summary, "t": t, "mode": summary.get("mode", "")}
    q = c.get("q_out_m3_s")
    arrived = None
    if "n_fracture" in c or "n_lost" in c:
        arrived = (np.nan_to_num(c.get("n_fracture", 0 * t)) + np.nan_to_num(c.get("n_lost", 0 * t))) > 0
    q0 = _num(st, "q0_m3_s")
    if not q0 > 0 and "q0_m3_s" in c and np.isfinite(c["q0_m3_s"]).any():
        q0 = c["q0_m3_s"][np.isfinite(c["q0_m3_s"])][-1]
    if not q0 > 0 and q is not None:
        before = np.where(~arrived)[0] if arrived is not None else np.array([], dtype=int)
        # Without grain counts the only defensible initial rate is the peak one.
        q0 = q[before[-1]] if len(before) else np.nanmax(q)
    run["q0"] = q0 if q0 > 0 else math.nan
    if q is not None and run["q0"] > 0:
        run["q_ratio"] = q / run["q0"]
    elif "q_ratio" in c:
        run["q_ratio"] = c["q_ratio"]
    vf = _num(st, "fracture_volume_m3")
    if not vf > 0:
        vf = fracture_volume
    if "passed_volume_m3" in c:
        vol = c["passed_volume_m3"]
    elif q is not None:
        vol = _trapezoid(t, q)
    else:
        vol = None
    if not vf > 0 and vol is not None and "passed_ratio" in c:
        ok = np.isfinite(c["passed_ratio"]) & (c["passed_ratio"] > 0)
        if ok.any():
            vf = float(np.median(vol[ok] / c["passed_ratio"][ok]))
    run["vf"] = vf if vf > 0 else math.nan
    if vol is not None:
        run["passed_volume"] = vol
    if vol is not None and run["vf"] > 0:
        run["passed_ratio"] = vol / run["vf"]
    elif "passed_ratio" in c:
        run["passed_ratio"] = c["passed_ratio"]
    if run["q0"] > 0 and run["vf"] > 0:
        run["t_star"] = t * run["q0"] / run["vf"]
    elif "t_dimensionless" in c:
        run["t_star"] = c["t_dimensionless"]
    # Events: the summary's, else the first row with a bridge / a plug.
    run["first_bridge_time"] = _num(st, "first_bridge_time_s")
    run["first_bridge_distance"] = _num(st, "first_bridge_distance_m")
    run["plug_time"] = _num(st, "plug_time_s")
    if math.isnan(run["first_bridge_time"]) and "n_bridges" in c:
        hit = np.where(np.nan_to_num(c["n_bridges"]) > 0)[0]
        if len(hit):
            run["first_bridge_time"] = t[hit[0]]
            if "plug_front_m" in c:
                run["first_bridge_distance"] = c["plug_front_m"][hit[0]]
    if math.isnan(run["plug_time"]) and "plugged" in c:
        hit = np.where(np.nan_to_num(c["plugged"]) > 0)[0]
        if len(hit):
            run["plug_time"] = t[hit[0]]
    run["plug_threshold"] = _num(st, "plug_threshold")
    run["columns"] = c
    return run


def at_time(run, key, when):
    """run[key] at the sample nearest to time `when` (NaN when either is missing)."""
    if key not in run or not np.isfinite(when):
        return math.nan
    return run[key][int(np.argmin(np.abs(run["t"] - when)))]


def _mark_events(ax, run, xkey, ykey, color):
    for when, marker, name in ((run["first_bridge_time"], "^", "first bridge"), (run["plug_time"], "o", "plug")):
        x, y = at_time(run, xkey, when), at_time(run, ykey, when)
        if np.isfinite(x) and np.isfinite(y):
            ax.plot([x], [y], marker, color=color, mfc="none", ms=8)


def plot_loss_rate(runs, path, title="Loss rate (Lee et al. 2022, Fig. 12 form)"):
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    drawn = 0
    thresholds = set()
    for i, run in enumerate(runs):
        if "q_ratio" not in run or "passed_ratio" not in run:
            print(f"fig. 12: skip {run['label']}: needs Q/Q0 and V/V_f", file=sys.stderr)
            continue
        color = f"C{i % 10}"
        ax.plot(run["passed_ratio"], run["q_ratio"], "-", color=color, label=run["label"])
        _mark_events(ax, run, "passed_ratio", "q_ratio", color)
        if np.isfinite(run["plug_threshold"]):
            thresholds.add(run["plug_threshold"])
        drawn += 1
    for th in sorted(thresholds):
        ax.axhline(th, color="0.5", ls="--", lw=0.8)
        ax.text(ax.get_xlim()[1], th, f" plug threshold {th:g}", va="bottom", ha="right", fontsize=8, color="0.4")
    ax.plot([], [], "k^", mfc="none", label="first bridge")
    ax.plot([], [], "ko", mfc="none", label="plug")
    return _finish(fig, ax, path, drawn, "passed volume / fracture volume  $V/V_f$",
                   "dimensionless loss rate  $Q/Q_0$", title)


def plot_cumulative_loss(runs, path, title="Cumulative loss (Lee et al. 2022, Fig. 13 form)"):
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    drawn = 0
    tmax = 0
    vf = math.nan
    for i, run in enumerate(runs):
        if "passed_volume" not in run or "t_star" not in run:
            print(f"fig. 13: skip {run['label']}: needs the passed volume and t*", file=sys.stderr)
            continue
        color = f"C{i % 10}"
        run["loss_cm3"] = run["passed_volume"] * 1e6
        ax.plot(run["t_star"], run["loss_cm3"], "-", color=color, label=run["label"])
        _mark_events(ax, run, "t_star", "loss_cm3", color)
        tmax = max(tmax, np.nanmax(run["t_star"]))
        vf = run["vf"] if math.isnan(vf) else vf
        drawn += 1
    if drawn and tmax > 0 and np.isfinite(vf):
        # With Q = Q0 throughout the loss grows as V = t* V_f: the unplugged reference line.
        ax.plot([0, tmax], [0, tmax * vf * 1e6], ":", color="0.4", label="no plug ($Q = Q_0$)")
    ax.set_xlabel("dimensionless time  $t^* = t\\,Q_0/V_f$")
    ax.set_ylabel("cumulative loss (cm$^3$)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    if drawn:
        ax.legend(fontsize=8)
    return _save(fig, path, drawn)


def _finish(fig, ax, path, drawn, xlabel, ylabel, title):
    """Labels, a floor at 0, title, grid and legend; then saved (or dropped when nothing was drawn)."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    if drawn:
        ax.legend(fontsize=8)
    return _save(fig, path, drawn)


def _save(fig, path, drawn):
    if not drawn:
        plt.close(fig)
        print("nothing to plot for", path, file=sys.stderr)
        return False
    fig.tight_layout()
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("wrote", path)
    return True


def ensembles_in(folders):
    """(label, [member folders]) per ensemble: the seed=N folders under each folder (or under
    its key=value folders), grouped by their parent, in sorted order."""
    groups = {}
    for top in folders:
        for member in sorted(glob.glob(os.path.join(top, "seed=*")) + glob.glob(os.path.join(top, "*", "seed=*"))):
            groups.setdefault(os.path.dirname(member), []).append(member)
    return [(os.path.basename(os.path.normpath(parent)), sorted(m, key=lambda f: int(f.rsplit("=", 1)[1])))
            for parent, m in sorted(groups.items())]


def plot_ensemble_bands(ensembles, xkey, ykey, path, xlabel, ylabel, title, scale=1.0):
    """Median of the members' y(x) on a common grid, inside the members' range; x must grow along
    each member's history (V/V_f and t* do)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    drawn = 0
    for i, (label, runs) in enumerate(ensembles):
        curves = [r for r in runs if xkey in r and ykey in r]
        if not curves:
            continue
        ends = [np.nanmax(r[xkey]) for r in curves]
        x = np.linspace(0, min(ends), 200)
        ys = []
        for r in curves:
            ok = np.isfinite(r[xkey]) & np.isfinite(r[ykey])
            ys.append(np.interp(x, r[xkey][ok], r[ykey][ok] * scale))
        ys = np.array(ys)
        color = f"C{i % 10}"
        ax.fill_between(x, ys.min(axis=0), ys.max(axis=0), color=color, alpha=0.2, lw=0)
        ax.plot(x, np.median(ys, axis=0), "-", color=color, label=f"{label} ({len(curves)} members)")
        drawn += 1
    return _finish(fig, ax, path, drawn, xlabel, ylabel, title)


def runs_of_sweep(sweep_dir):
    with open(os.path.join(sweep_dir, "sweep.json")) as f:
        sw = json.load(f)
    return [(r["folder"] if os.path.isabs(r["folder"]) or os.path.isdir(r["folder"])
             else os.path.join(sweep_dir, os.path.basename(r["folder"])), f"{r['key']} = {r['value']}")
            for r in sw["runs"]]


# ---- synthetic runs (--demo): exercise every path, including missing columns ----------------
def write_demo(dst):
    """Three runs shaped like the reference's Fig. 12 (no plug at 10 %, plugs at 15 and 20 %)
    and a fourth with only t_s and q_out_m3_s and no summary, to exercise the fallbacks."""
    vf, q0 = 3e-3 * 25.4e-3 * 342.9e-3, 2.0e-5
    t = np.linspace(0, 2.0, 201)
    folders = []
    for name, t_bridge, floor, plug in (("smp10", 0.6, 0.55, False), ("smp15", 0.5, 0.04, True),
                                        ("smp20", 0.4, 0.02, True)):
        arrive = 0.2
        ramp = np.clip((t - t_bridge) / 0.5, 0, 1)
        spike = 1 + 0.3 * np.exp(-((t - arrive - 0.05) / 0.05) ** 2) * (t > arrive)
        q = q0 * np.minimum(1, t / 0.1) * spike * (1 - (1 - floor) * ramp)
        n_frac = np.where(t >= arrive, (30 * (t - arrive)).astype(int) + 1, 0)
        n_br = np.where(t >= t_bridge, 1 + (3 * (t - t_bridge)).astype(int), 0)
        q0_row = np.where(t < arrive, q, q0)
        folder = os.path.join(dst, name)
        os.makedirs(folder, exist_ok=True)
        vol = _trapezoid(t, q)
        plugged = (n_br > 0) & (q / q0 < 0.1)
        with open(os.path.join(folder, "wb_loss.csv"), "w") as f:
            f.write(",".join(LOSS_COLUMNS) + "\n")
            for k in range(len(t)):
                front = 2e-3 + 1e-3 * (t[k] - t_bridge) if n_br[k] else math.nan
                vals = [t[k], q[k], q0_row[k], q[k] / q0_row[k] if q0_row[k] > 0 else math.nan,
                        2.7e6, math.nan, vol[k], vol[k] / vf, t[k] * q0_row[k] / vf, 100, n_frac[k],
                        0, n_br[k], front, 0.02 * n_br[k] if n_br[k] else math.nan, int(plugged[k])]
                f.write(",".join(f"{v:.9g}" if isinstance(v, float) else str(v) for v in vals) + "\n")
        hit = np.where(plugged)[0]
        summary = {"mode": "unresolved", "study": {
            "q0_m3_s": q0, "q0_rule": "pre-arrival", "fracture_volume_m3": vf, "plug_threshold": 0.1,
            "first_bridge_time_s": float(t[np.argmax(n_br > 0)]), "first_bridge_distance_m": 2e-3,
            "plug_time_s": float(t[hit[0]]) if len(hit) else None, "plugged": bool(plug)}}
        with open(os.path.join(folder, "wb_summary.json"), "w") as f:
            json.dump(summary, f, indent=2)
        folders.append(folder)
    bare = os.path.join(dst, "bare")
    os.makedirs(bare, exist_ok=True)
    with open(os.path.join(bare, "wb_loss.csv"), "w") as f:
        f.write("t_s,q_out_m3_s\n")
        for k in range(len(t)):
            f.write(f"{t[k]:.9g},{q0 * min(1.0, t[k] / 0.1) * (1 - 0.5 * min(1.0, t[k] / 2)):.9g}\n")
    folders.append(bare)
    return folders, vf


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="*", help="run folders")
    ap.add_argument("--sweep", help="a tools/sweep folder (its sweep.json lists the runs)")
    ap.add_argument("--labels", nargs="*", help="legend labels, one per run folder")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs", "img"))
    ap.add_argument("--prefix", default="study")
    ap.add_argument("--fracture-volume", type=float, default=math.nan, help="V_f (m³) when no summary gives it")
    ap.add_argument("--demo", metavar="DIR", help="write synthetic runs to DIR and plot them there")
    ap.add_argument("--ensemble", nargs="+", metavar="DIR",
                    help="ensemble folders (tools/ensemble, or tools/sweep of ensembles): median and band")
    args = ap.parse_args()
    fv = args.fracture_volume
    if args.ensemble:
        # A member without a summary has not finished (or is running); a diverged one has no
        # curve to show: both left out, and said.
        ensembles = []
        for label, members in ensembles_in(args.ensemble):
            loaded = [r for r in (load_run(f, None, fv) for f in members) if r is not None]
            runs = [r for r in loaded if r["summary"].get("status") in ("completed", "bridged")]
            if len(runs) < len(members):
                print(f"{label}: {len(members) - len(runs)} of {len(members)} members unfinished, diverged "
                      "or failed, left out", file=sys.stderr)
            ensembles.append((label, runs))
        if not ensembles:
            ap.error("no seed=N member folders under " + ", ".join(args.ensemble))
        ok1 = plot_ensemble_bands(ensembles, "passed_ratio", "q_ratio",
                                  os.path.join(args.out, f"{args.prefix}-loss-rate.png"),
                                  "passed volume / fracture volume  $V/V_f$", "dimensionless loss rate  $Q/Q_0$",
                                  "Loss rate (Lee et al. 2022, Fig. 12 form): median and range of the members")
        ok2 = plot_ensemble_bands(ensembles, "t_star", "passed_volume",
                                  os.path.join(args.out, f"{args.prefix}-cumulative-loss.png"),
                                  "dimensionless time  $t^* = t\\,Q_0/V_f$", "cumulative loss (cm$^3$)",
                                  "Cumulative loss (Lee et al. 2022, Fig. 13 form): median and range", scale=1e6)
        return 0 if (ok1 or ok2) else 1
    pairs = []
    if args.demo:
        folders, fv = write_demo(args.demo)
        pairs = [(f, os.path.basename(f)) for f in folders]
        args.out = args.demo
    if args.sweep:
        pairs += runs_of_sweep(args.sweep)
    labels = args.labels or []
    pairs += [(f, labels[i] if i < len(labels) else None) for i, f in enumerate(args.runs)]
    if not pairs:
        ap.error("give run folders, --sweep DIR or --demo DIR")
    runs = [r for r in (load_run(f, lab, fv) for f, lab in pairs) if r is not None]
    ok1 = plot_loss_rate(runs, os.path.join(args.out, f"{args.prefix}-loss-rate.png"))
    ok2 = plot_cumulative_loss(runs, os.path.join(args.out, f"{args.prefix}-cumulative-loss.png"))
    return 0 if (ok1 or ok2) else 1


if __name__ == "__main__":
    sys.exit(main())
