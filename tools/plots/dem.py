#!/usr/bin/python3
"""Plots of the DEM validation cases (docs/validation/dem.md).

Usage: BRIDGELB_VALIDATION_OUT=out build/bridgelb validate dem-restitution-hooke ... --json
       /usr/bin/python3 tools/plots/dem.py out [docs/img]
Reads the CSV series the dem-* cases write and writes docs/img/dem-*.png.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

src = sys.argv[1] if len(sys.argv) > 1 else "out"
dst = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__), "..", "..", "docs", "img")
os.makedirs(dst, exist_ok=True)


def rows(name):
    path = os.path.join(src, name)
    if not os.path.exists(path):
        print("missing", path)
        return None
    with open(path) as f:
        return list(csv.DictReader(f))


def save(fig, name):
    fig.tight_layout()
    fig.savefig(os.path.join(dst, name), dpi=110)
    plt.close(fig)
    print("wrote", os.path.join(dst, name))


# Restitution: measured vs input, both laws, pair and wall, clipped or not.
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
for ax, law in zip(axes, ["hooke", "hertz"]):
    r = rows(f"dem-restitution-{law}.csv")
    if not r:
        continue
    for clip, mk in [("0", "o"), ("1", "s")]:
        for cfg, col in [("pair", "C0"), ("wall", "C1")]:
            sel = [x for x in r if x["clip"] == clip and x["config"] == cfg and float(x["e_input"]) < 1]
            ax.plot([float(x["e_input"]) for x in sel], [float(x["e_measured"]) for x in sel], mk, color=col,
                    mfc="none" if clip == "1" else col, label=f"{cfg}, clip {'on' if clip == '1' else 'off'}")
        sel = [x for x in r if x["clip"] == clip and float(x["e_input"]) < 1]
        ax.plot([float(x["e_input"]) for x in sel], [float(x["e_reference"]) for x in sel], "k+", ms=12)
    ax.plot([0, 1], [0, 1], "k:", lw=0.8)
    ax.set_xlabel("input restitution e")
    ax.set_ylabel("measured restitution")
    ax.set_title(f"{law}: + = reference (docs/references.md §5.1/5.2)")
    ax.legend(fontsize=8)
save(fig, "dem-restitution.png")

# Force against overlap for one hertz impact, clipped and not.
fig, ax = plt.subplots(figsize=(5.5, 4))
for clip in ["0", "1"]:
    r = rows(f"dem-restitution-hertz-series-clip{clip}.csv")
    if r:
        d = np.array([float(x["overlap_m"]) for x in r])
        f = np.array([float(x["normal_force_N"]) for x in r])
        m = d > 0
        ax.plot(d[m] * 1e6, f[m], label=f"clip {'on' if clip == '1' else 'off'}")
ax.axhline(0, color="k", lw=0.5)
ax.set_xlabel("overlap (µm)")
ax.set_ylabel("normal force (N)")
ax.set_title("hertz pair impact, e = 0.5, v = 1 m/s")
ax.legend()
save(fig, "dem-restitution-series.png")

r = rows("dem-sliding.csv")
if r:
    t = np.array([float(x["t_s"]) for x in r])
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(t, [float(x["v_m_s"]) for x in r], label="v")
    ax.plot(t, [float(x["omega_R_m_s"]) for x in r], label="ωR")
    mu, g, v0 = 0.8, 9.81, 1.0
    ax.axvline(2 * v0 / (7 * mu * g), color="k", ls=":", label="2v0/(7μg)")
    ax.axhline(5 * v0 / 7, color="k", ls="--", lw=0.8, label="5v0/7")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("m/s")
    ax.set_title("dem-sliding: sphere launched sliding, μ = 0.8")
    ax.legend()
    save(fig, "dem-sliding.png")

r = rows("dem-rolling-cdt.csv")
if r:
    t = np.array([float(x["t_s"]) for x in r])
    x = np.array([float(q["x_m"]) for q in r])
    mur, g, v0 = 0.1, 9.81, 0.1
    a = 5 / 7 * mur * g
    ts = v0 / a
    tt = np.linspace(0, ts, 100)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(t, x * 1e3, label="DEM (cdt)")
    ax.plot(tt, (v0 * tt - 0.5 * a * tt ** 2) * 1e3, "k--", label="analytic, s = 7v0²/(10μ_r g)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance rolled (mm)")
    ax.set_title("dem-rolling-cdt: μ_r = 0.1, v0 = 0.1 m/s")
    ax.legend()
    save(fig, "dem-rolling-cdt.png")

r = rows("dem-cohesion-sjkr.csv")
if r:
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for k in sorted({x["k_coh"] for x in r}, key=float):
        sel = [x for x in r if x["k_coh"] == k]
        eq = float(sel[0]["overlap_eq_m"])
        ax.plot([float(x["t_s"]) for x in sel], [float(x["overlap_m"]) / eq for x in sel], label=f"k = {float(k):g} J/m³")
    ax.axhline(1, color="k", ls="--", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("overlap / equilibrium overlap")
    ax.set_title("dem-cohesion-sjkr: two spheres released at rest")
    ax.legend()
    save(fig, "dem-cohesion.png")

r = rows("dem-energy.csv")
if r:
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot([float(x["t_s"]) for x in r], [float(x["relative_change"]) for x in r])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("E/E0 − 1")
    ax.set_title("dem-energy: 1000 elastic spheres, 1e5 steps")
    save(fig, "dem-energy.png")

r = rows("dem-repose.csv")
if r:
    fig, ax = plt.subplots(figsize=(6, 4))
    for m in sorted({x["mu_r"] for x in r}, key=float):
        sel = [x for x in r if x["mu_r"] == m]
        ax.plot([float(x["radius_m"]) * 1e3 for x in sel], [float(x["height_m"]) * 1e3 for x in sel], ".-",
                label=f"μ_r = {float(m):g}")
    ax.set_xlim(0, 60)
    ax.set_xlabel("radial distance (mm)")
    ax.set_ylabel("heap surface height (mm)")
    ax.set_title("dem-repose: column collapse")
    ax.legend()
    save(fig, "dem-repose.png")
