#!/usr/bin/python3
"""Plots and merged bins of `bridgelb compare-drag` studies (docs/study/drag-closure.md).

Usage:  /usr/bin/python3 tools/plots/drag_closure.py OUT_PREFIX STUDY_FOLDER [STUDY_FOLDER ...]

Each STUDY_FOLDER holds grains.csv, configs.csv and convergence.csv of one compare-drag run. The
folders are merged: a configuration (kind, solid fraction, d/h, seed) that two folders both hold
is taken once, from the first folder that names it, so later runs can add seeds to earlier ones
(`--first-seed`). Writes:
  OUT_PREFIX-ratio.png        per-grain |F_unresolved|/|F_resolved| against the local solid
                              fraction (suspensions and packings) and, for slots, against the gap
                              to the nearest wall; one colour per unresolved set-up;
  OUT_PREFIX-convergence.png  the resolved mean force against 1/n, n cells per d (configurations
                              run at three or more resolutions);
  OUT_PREFIX-bins.md          the merged bins: by local solid fraction, d/h and wall gap, each with
                              the configurations and grains in it, the mean ratio with its 95 %
                              interval and the mean cosine; the conductance ratio per nominal solid
                              fraction and d/h; the resolved mean force of the periodic
                              configurations against the fit of Tenneti, Garg & Subramaniam (2011);
  OUT_PREFIX-bins.json        the same numbers.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PHI_EDGES = [0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 1.0]
GAP_EDGES = [-1.0, 0.1, 0.25, 0.5, 1.0, math.inf]


def rows(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def config_key(r):
    # the solid fraction as written (4 decimals) identifies the nominal configuration
    return (r["kind"], round(float(r["phi"]), 3), round(float(r["d_over_h"]), 3), int(r["seed"]))


def setup_of(r):
    return (r["law"], float(r["dx_over_d"]), float(r["width"]))


def setup_name(s):
    return f"{s[0]} dx={s[1]:.3g}d w={s[2]:g}"


def mean_ci(v):
    """Mean and the half-width of its 95 % interval (1.96 s/sqrt(n); n >= 2)."""
    n = len(v)
    if n == 0:
        return math.nan, math.nan
    m = sum(v) / n
    if n < 2:
        return m, math.nan
    s2 = sum((x - m) ** 2 for x in v) / (n - 1)
    return m, 1.96 * math.sqrt(s2 / n)


def bin_label(x, edges):
    for lo, hi in zip(edges[:-1], edges[1:]):
        if lo <= x < hi:
            return (lo, hi)
    return None


def tgs_force(phi, re):
    """Mean drag on a grain of a fixed random bed, F / (3 pi mu d U_s) with U_s the superficial
    velocity: the fit of Tenneti, Garg & Subramaniam (2011, Int. J. Multiphase Flow 37:1072,
    Eqs. 16-18; fitted on 0.1 <= phi <= 0.5, 0.01 <= Re <= 300, Re = rho U_s d / mu)."""
    f_isol = 1 + 0.15 * re ** 0.687
    f_phi = 5.81 * phi / (1 - phi) ** 3 + 0.48 * phi ** (1 / 3) / (1 - phi) ** 4
    f_phi_re = phi ** 3 * re * (0.95 + 0.61 * phi ** 3 / (1 - phi) ** 2)
    return f_isol / (1 - phi) ** 3 + f_phi + f_phi_re


def merge(folders):
    """Rows of every folder, each configuration taken from the first folder that holds it."""
    grains, configs, conv, owner = [], [], [], {}
    for d in folders:
        g, c, v = (rows(os.path.join(d, f)) for f in ("grains.csv", "configs.csv", "convergence.csv"))
        here = {config_key(r) for r in g} | {config_key(r) for r in v}
        new = {k for k in here if k not in owner}
        for k in new:
            owner[k] = d
        grains += [r for r in g if config_key(r) in new]
        configs += [r for r in c if config_key(r) in new]
        conv += [r for r in v if config_key(r) in new]
    return grains, configs, conv


def bins_tables(grains, configs, conv, reynolds=5.0):
    out = {"local_phi": [], "d_over_h": [], "wall_gap": [], "conductance": [], "tgs": []}
    periodic = [g for g in grains if g["kind"] in ("suspension", "packing")]
    slots = [g for g in grains if g["kind"] == "slot"]
    for s in sorted({setup_of(g) for g in grains}):
        def add(table, key, sel, label):
            ratio = [float(g["ratio"]) for g in sel]
            m, h = mean_ci(ratio)
            out[table].append({"setup": setup_name(s), key: label,
                               "configurations": len({config_key(g) for g in sel}),
                               "grains": len(sel), "ratio": m, "ci95": h,
                               "cosine": mean_ci([float(g["cosine"]) for g in sel])[0]})
        mine = [g for g in periodic if setup_of(g) == s]  # slots: by d/h and wall gap
        for lo, hi in zip(PHI_EDGES[:-1], PHI_EDGES[1:]):
            sel = [g for g in mine if lo <= float(g["local_phi"]) < hi]
            if sel:
                add("local_phi", "bin", sel, f"{lo:g}-{hi:g}")
        myslots = [g for g in slots if setup_of(g) == s]
        for dh in sorted({round(float(g["d_over_h"]), 2) for g in myslots}):
            add("d_over_h", "bin", [g for g in myslots if round(float(g["d_over_h"]), 2) == dh], f"{dh:.2f}")
        for lo, hi in zip(GAP_EDGES[:-1], GAP_EDGES[1:]):
            sel = [g for g in myslots if lo <= float(g["wall_gap"]) < hi]
            if sel:
                add("wall_gap", "bin", sel, f"< {hi:g}" if lo < 0 else (f">= {lo:g}" if math.isinf(hi) else f"{lo:g}-{hi:g}"))
        # conductance: G_u / G_r per configuration, by kind and nominal phi (and d/h)
        mycfg = [c for c in configs if setup_of(c) == s]
        for key in sorted({(c["kind"], round(float(c["phi"]), 2), round(float(c["d_over_h"]), 2)) for c in mycfg}):
            sel = [c for c in mycfg if (c["kind"], round(float(c["phi"]), 2), round(float(c["d_over_h"]), 2)) == key]
            m, h = mean_ci([float(c["gradient_ratio"]) for c in sel])
            out["conductance"].append({"setup": setup_name(s), "kind": key[0], "phi": key[1], "d_over_h": key[2],
                                       "configurations": len(sel), "gradient_ratio": m, "ci95": h,
                                       "law_over_resolved": mean_ci([float(c.get("law_over_resolved", "nan"))
                                                                     for c in sel])[0]})
    # the resolved reference of the periodic configurations against the TGS fit, per nominal phi
    for kind in ("suspension", "packing"):
        sel = [c for c in conv if c["kind"] == kind]
        if not sel:
            continue
        finest = max(int(c["cells_per_d"]) for c in sel)
        for phi in sorted({round(float(c["phi"]), 2) for c in sel}):
            at = [c for c in sel if round(float(c["phi"]), 2) == phi and int(c["cells_per_d"]) == finest]
            if not at:
                continue
            f, h = mean_ci([float(c["mean_force"]) for c in at])
            phi_actual = sum(float(c["phi"]) for c in at) / len(at)
            fit = tgs_force(phi_actual, reynolds)
            out["tgs"].append({"kind": kind, "phi": phi_actual, "cells_per_d": finest, "configurations": len(at),
                               "resolved": f, "ci95": h, "tgs_fit": fit, "resolved_over_fit": f / fit})
    return out


def write_md(t, path):
    md = ["# compare-drag, merged bins", "",
          "Per grain |F_unresolved| / |F_resolved|, means with 95 % intervals (1.96 s/sqrt(n)); "
          "'configurations' counts the frozen configurations with a grain in the bin.", ""]

    def table(title, key, recs, cols):
        if not recs:
            return
        md.extend([f"## {title}", "", "| set-up | " + key + " | " + " | ".join(c[0] for c in cols) + " |",
                   "|---|---|" + "---|" * len(cols)])
        for r in recs:
            md.append(f"| {r['setup']} | {r['bin']} | " + " | ".join(c[1](r) for c in cols) + " |")
        md.append("")

    cols = [("configurations", lambda r: str(r["configurations"])), ("grains", lambda r: str(r["grains"])),
            ("ratio", lambda r: f"{r['ratio']:.3f}"), ("95 %", lambda r: f"± {r['ci95']:.3f}"),
            ("cosine", lambda r: f"{r['cosine']:.3f}")]
    table("By local solid fraction (suspensions and packings)", "local phi", t["local_phi"], cols)
    table("By grain-to-aperture ratio (slots)", "d/h", t["d_over_h"], cols)
    table("By gap to the nearest wall, in d (slots)", "wall gap", t["wall_gap"], cols)
    def section(title, header, lines):
        if lines:
            md.extend([f"## {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
                      + lines + [""])

    section("Mean pressure gradient at the same U_s, unresolved / resolved (inverse conductance ratio)",
            ["set-up", "kind", "phi", "d/h", "configurations", "ratio", "95 %", "law at the mean state / resolved"],
            [f"| {r['setup']} | {r['kind']} | {r['phi']:.2f} | {r['d_over_h']:.2f} | {r['configurations']} | "
             f"{r['gradient_ratio']:.3f} | ± {r['ci95']:.3f} | {r['law_over_resolved']:.3f} |" for r in t["conductance"]])
    section("The resolved reference against Tenneti, Garg & Subramaniam (2011)",
            ["kind", "phi", "cells per d", "configurations", "resolved mean F", "95 %", "TGS fit", "resolved / fit"],
            [f"| {r['kind']} | {r['phi']:.3f} | {r['cells_per_d']} | {r['configurations']} | "
             f"{r['resolved']:.3f} | ± {r['ci95']:.3f} | {r['tgs_fit']:.3f} | {r['resolved_over_fit']:.3f} |"
             for r in t["tgs"]])
    open(path, "w").write("\n".join(md) + "\n")


def plot_ratio(grains, prefix):
    setups = sorted({setup_of(g) for g in grains})
    periodic = [g for g in grains if g["kind"] in ("suspension", "packing")]
    slots = [g for g in grains if g["kind"] == "slot"]
    fig, axes = plt.subplots(1, 2 if slots else 1, figsize=(11 if slots else 6, 4.2), squeeze=False)
    ax = axes[0][0]
    for s in setups:
        sel = [g for g in periodic if setup_of(g) == s]
        if not sel:
            continue
        ax.scatter([float(g["local_phi"]) for g in sel], [float(g["ratio"]) for g in sel], s=6,
                   label=f"{s[0]}, dx = {s[1]:.2g} d, width {s[2]:g}", alpha=0.5)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(0.9, 1.1, color="0.9", zorder=0)
    ax.set_xlabel("local solid fraction (grains within 1.5 d)")
    ax.set_ylabel("|F_unresolved| / |F_resolved|")
    ax.set_title("suspensions and packings: per grain, same configuration and U_s")
    ax.legend(fontsize=7)
    if slots:
        ax = axes[0][1]
        for dh in sorted({round(float(g["d_over_h"]), 2) for g in slots}):
            for s in setups:
                sel = [g for g in slots if round(float(g["d_over_h"]), 2) == dh and setup_of(g) == s]
                if sel:
                    ax.scatter([float(g["wall_gap"]) for g in sel], [float(g["ratio"]) for g in sel], s=8,
                               label=f"d/h = {dh:.2f}, dx = {s[1]:.2g} d", alpha=0.6)
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axhspan(0.9, 1.1, color="0.9", zorder=0)
        ax.set_xlabel("gap to the nearest wall (d)")
        ax.set_ylabel("|F_unresolved| / |F_resolved|")
        ax.set_title("slots: by wall gap")
        ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(prefix + "-ratio.png", dpi=110)


def plot_convergence(conv, prefix):
    # configurations run at three or more resolutions, normalised by their finest force
    fig, ax = plt.subplots(figsize=(6, 4.2))
    keys = sorted({config_key(c) for c in conv})
    groups, colours = {}, plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k in keys:
        sel = sorted((c for c in conv if config_key(c) == k), key=lambda c: int(c["cells_per_d"]))
        if len(sel) < 3:
            continue
        group = k[0] + (f" d/h {k[2]:.2f}" if k[0] == "slot" else f" phi {k[1]:.3f}")
        colour = groups.get(group, colours[len(groups) % len(colours)])
        ax.plot([1 / int(c["cells_per_d"]) for c in sel],
                [float(c["mean_force"]) / float(sel[-1]["mean_force"]) for c in sel], "o-", color=colour,
                label=None if group in groups else group)
        groups[group] = colour
    if not groups:
        plt.close(fig)
        return
    ax.set_xlabel("1 / n  (n cells per d)")
    ax.set_ylabel("mean F / mean F at the finest n, resolved")
    ax.set_xlim(left=0)
    ax.set_title("resolved reference: convergence (each line one configuration)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(prefix + "-convergence.png", dpi=110)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    prefix, folders = sys.argv[1], sys.argv[2:]
    grains, configs, conv = merge(folders)
    if not grains:
        sys.exit("drag_closure.py: no grains.csv rows in " + ", ".join(folders))
    plot_ratio(grains, prefix)
    if conv:
        plot_convergence(conv, prefix)
    t = bins_tables(grains, configs, conv)
    write_md(t, prefix + "-bins.md")
    with open(prefix + "-bins.json", "w") as f:
        json.dump(t, f, indent=1)


if __name__ == "__main__":
    main()
