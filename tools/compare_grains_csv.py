#!/usr/bin/env python3
"""Compares the grains CSVs (<name>_grains.csv) of two coupled runs grain by grain (id, time).

Usage: compare_grains_csv.py A.csv B.csv [--max-dx M --until T] [--max-dT K]
Prints, per output time: the grains, max |x_a - x_b| (m) and max |f_a - f_b| (N), and with the
grains' temperatures in both (T_K, a run with [thermal]) max |T_a - T_b| (K).
With --max-dx M: exit 1 when, at an output time t <= --until, the two files do not hold the
same grains or a grain's position differs by more than M (later rows are printed only: once
the runs drift apart, an injector's draws may place other grains). With --max-dT K likewise for
the temperatures (both files must hold them). Standard library only."""
import argparse
import csv
import sys


def rows(path):
    out = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            out.setdefault(float(r["t_s"]), {})[int(r["id"])] = (
                [float(r[k]) for k in ("x_m", "y_m", "z_m")],
                [float(r[k]) for k in ("fx_N", "fy_N", "fz_N")],
                float(r["T_K"]) if r.get("T_K") not in (None, "") else None,
            )
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--max-dx", type=float, default=None)
    ap.add_argument("--until", type=float, default=float("inf"))
    ap.add_argument("--max-dT", dest="max_dT", type=float, default=None)
    o = ap.parse_args()
    a, b = rows(o.a), rows(o.b)
    ok = [t for t in a if t <= o.until] == [t for t in b if t <= o.until]
    if not ok:
        print(f"output times up to {o.until:g} s differ")
    for t in sorted(a):
        ga, gb = a[t], b.get(t, {})
        checked = o.max_dx is not None and t <= o.until
        if sorted(ga) != sorted(gb):
            print(f"t = {t:.6g} s: grains differ ({len(ga)} against {len(gb)})", flush=True)
            ok = ok and not checked
            continue
        dx = max((abs(p - q) for i in ga for p, q in zip(ga[i][0], gb[i][0])), default=0.0)
        df = max((abs(p - q) for i in ga for p, q in zip(ga[i][1], gb[i][1])), default=0.0)
        temps = [(ga[i][2], gb[i][2]) for i in ga]
        with_T = bool(temps) and all(p is not None and q is not None for p, q in temps)
        dT = max((abs(p - q) for p, q in temps), default=0.0) if with_T else None
        print(f"t = {t:.6g} s: {len(ga)} grains, max |dx| {dx:.3g} m, max |df| {df:.3g} N"
              + (f", max |dT| {dT:.3g} K" if with_T else ""), flush=True)
        if checked and dx > o.max_dx:
            ok = False
        if o.max_dT is not None and t <= o.until and ga and (not with_T or dT > o.max_dT):
            ok = False
    return 0 if ok or (o.max_dx is None and o.max_dT is None) else 1


if __name__ == "__main__":
    sys.exit(main())
