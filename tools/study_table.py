#!/usr/bin/python3
"""One Markdown table row per study run, from its loss CSV and grains CSV (docs/study.md §2b).

Usage:
  /usr/bin/python3 tools/study_table.py LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--mouth-y 12.7e-3]

Columns: end time; Q0; the first bridge's time and depth from the mouth plane (plug_front_m,
negative on the pipe side); samples with a bridge (all, and in the last 0.5 s); whether any
sample was plugged; Q/Q0 at the end, its minimum after t = 1 s and its mean over the last
0.5 s; V/V_f; the pressure drop across the fracture over the last 0.5 s; the share of the loss
fed through x_min and x_max (the loss CSV's q_x_min_m3_s / q_x_max_m3_s, inflows negative);
grains in the pipe / fracture / lost; the x range of the grains inside the fracture at the
grains CSV's last time (a grain is inside when its centre is past the mouth plane y = --mouth-y,
the pipe radius of the reference-study wellbore).
"""
import argparse
import csv
import glob
import math


def num(row, key):
    v = row.get(key, "")
    try:
        return float(v)
    except ValueError:
        return math.nan


def mean(values):
    values = [v for v in values if math.isfinite(v)]
    return sum(values) / len(values) if values else math.nan


def row_of(label, folder, mouth_y):
    rows = list(csv.DictReader(open(glob.glob(folder + "/*_loss.csv")[0])))[1:]
    last = rows[-1]
    q0 = num(last, "q0_m3_s")
    t_end = num(last, "t_s")
    late = [r for r in rows if num(r, "t_s") > t_end - 0.5]
    first = next((r for r in rows if num(r, "n_bridges") > 0), None)
    bridged = sum(1 for r in rows if num(r, "n_bridges") > 0)
    bridged_late = sum(1 for r in late if num(r, "n_bridges") > 0)
    q_late = mean([num(r, "q_out_m3_s") for r in late])
    q_min = min(num(r, "q_out_m3_s") for r in rows if num(r, "t_s") > 1.0) / q0
    share = [-mean([num(r, k) for r in late]) / q_late * 100 for k in ("q_x_min_m3_s", "q_x_max_m3_s")]
    plugged = any(num(r, "plugged") > 0 for r in rows)
    grains = list(csv.DictReader(open(glob.glob(folder + "/*_grains.csv")[0])))
    t_g = max(float(g["t_s"]) for g in grains)
    inside = sorted(float(g["x_m"]) * 1e3 for g in grains if float(g["t_s"]) == t_g and float(g["y_m"]) > mouth_y)
    fb_t = f"{num(first, 't_s'):.2f}" if first else "—"
    fb_d = f"{num(first, 'plug_front_m') * 1e3:+.1f}" if first else "—"
    span = f"{inside[0]:.0f}–{inside[-1]:.0f} (t = {t_g:.1f} s)" if inside else "—"
    return (f"| {label} | {t_end:.2f} | {q0 * 1e6:.2f} | {fb_t} | {fb_d} | {bridged} of {len(rows)} "
            f"({bridged_late} of {len(late)} in the last 0.5 s) | {'yes' if plugged else 'no'} | "
            f"{num(last, 'q_ratio'):.3f} | {q_min:.3f} | {q_late / q0:.3f} | {num(last, 'passed_ratio'):.2f} | "
            f"{mean([num(r, 'dp_pa') for r in late]):.0f} | {share[0]:.0f} / {share[1]:.0f} % | "
            f"{int(num(last, 'n_wellbore'))} / {int(num(last, 'n_fracture'))} / {int(num(last, 'n_lost'))} | {span} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_DIR")
    ap.add_argument("--mouth-y", type=float, default=12.7e-3, help="y of the mouth plane (m)")
    a = ap.parse_args()
    for spec in a.runs:
        label, folder = spec.split("=", 1)
        print(row_of(label, folder, a.mouth_y))


if __name__ == "__main__":
    main()
