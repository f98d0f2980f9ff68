#!/usr/bin/python3
"""Plots of the rheology validation cases from their CSV profiles.

Usage: BRIDGELB_VALIDATION_OUT=DIR build/bridgelb validate powerlaw-slit-n0.5 ... ; then
       /usr/bin/python3 tools/plots/rheology.py DIR docs/img
Writes docs/img/rheology-<case>.png, simulation (markers) against the analytic profile (line).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def slit(src, dst, name, title):
    d = read(os.path.join(src, f"rheology-{name}.csv"))
    fig, ax = plt.subplots(figsize=(5, 3.6))
    o = np.argsort(d["y_over_h"])
    ax.plot(d["y_over_h"][o], d["u_analytic_over_umax"][o], "k-", lw=1, label="analytic")
    c = d["clamped"] > 0
    ax.plot(d["y_over_h"][~c], d["u_over_umax"][~c], "o", ms=3.5, mfc="none", label="bridgelb")
    if c.any():
        ax.plot(d["y_over_h"][c], d["u_over_umax"][c], "rs", ms=4, label="clamped ν cells")
    ax.set_xlabel("y / h")
    ax.set_ylabel("u / u_max (analytic)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(dst, f"rheology-{name}.png"), dpi=120)
    plt.close(fig)


def pipe(src, dst):
    d = read(os.path.join(src, "rheology-powerlaw-pipe-n0.5.csv"))
    fig, ax = plt.subplots(figsize=(5, 3.6))
    o = np.argsort(d["r_over_R"])
    ax.plot(d["r_over_R"][o], d["u_analytic_over_umax"][o], "k-", lw=1, label="analytic")
    ax.plot(d["r_over_R"], d["u_over_umax"], "o", ms=3.5, mfc="none", label="bridgelb (Bouzidi walls)")
    ax.set_xlabel("y / R (through the axis)")
    ax.set_ylabel("u / u_max")
    ax.set_title("power-law pipe, n = 0.5, R = 16 cells", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(dst, "rheology-powerlaw-pipe-n0.5.png"), dpi=120)
    plt.close(fig)


def main():
    src, dst = sys.argv[1], sys.argv[2]
    os.makedirs(dst, exist_ok=True)
    slit(src, dst, "powerlaw-slit-n0.5", "power-law slit, n = 0.5, h = 32 cells")
    slit(src, dst, "powerlaw-slit-n1.5", "power-law slit, n = 1.5, h = 32 cells")
    slit(src, dst, "bingham-slit", "Bingham slit (Papanastasiou), y0/h = 0.3, h = 32 cells")
    slit(src, dst, "powerlaw-start-from-rest", "SI mud n = 0.4 from rest, 3 mm slit, 32 cells")
    pipe(src, dst)


if __name__ == "__main__":
    main()
