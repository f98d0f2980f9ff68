#!/usr/bin/python3
"""Plots of one bridgelb run folder: the outflow through each open face against time
(<name>_flux.png) and the velocity magnitude of the last VTK frame on two planes — along the
pipe at mid-aperture, and across the pipe and fracture mouth (<name>_velocity.png).
Usage: /usr/bin/python3 tools/plot_run.py OUT_DIR"""
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vti  # noqa: E402


def plot_flux(csv, png):
    data = np.genfromtxt(csv, delimiter=",", names=True)
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for name in data.dtype.names:
        if name.startswith("Q_out_"):
            face = name[len("Q_out_"):-len("_m3_s")]
            ax.plot(data["time_s"], data[name] * 1e6, label=f"out through {face}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("outflow [cm³/s]")
    ax.axhline(0, color="k", lw=0.5)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def plot_velocity(vti_file, png):
    d = vti.read_vti(vti_file)
    u = d["fields"]["velocity [m/s]"]
    speed = np.linalg.norm(u, axis=-1)
    solid = d["fields"].get("cell_flag")
    h, o = d["spacing"], d["origin"]
    nx, ny, nz = d["nx"], d["ny"], d["nz"]
    zc, xc = nz // 2, nx // 2
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), gridspec_kw={"width_ratios": [nx, nz]})
    for ax, sl, ext, xl, title in (
        (axes[0], np.s_[zc, :, :], [o[0], o[0] + nx * h, o[1], o[1] + ny * h], "x [m] (pipe axis)",
         "mid-aperture plane z = 0"),
        (axes[1], np.s_[:, :, xc], [o[2], o[2] + nz * h, o[1], o[1] + ny * h], "z [m] (aperture)",
         "cross-section at mid-length"),
    ):
        img = speed[sl]
        if solid is not None:
            img = np.ma.masked_where(solid[sl] != 0, img)
        if ax is axes[1]:
            img = img.T
        m = ax.imshow(img if ax is axes[1] else img, origin="lower", extent=ext, cmap="viridis", aspect="equal")
        ax.set_xlabel(xl)
        ax.set_ylabel("y [m] (fracture →)")
        ax.set_title(title, fontsize=10)
    fig.colorbar(m, ax=axes, label="|u| [m/s]", shrink=0.85)
    t = d["meta"].get("time [s]", "?")
    fig.suptitle(f"{os.path.basename(vti_file)}  t = {t} s", fontsize=10)
    fig.savefig(png, dpi=120)
    plt.close(fig)


def main(out_dir):
    for csv in glob.glob(os.path.join(out_dir, "*_flux.csv")):
        plot_flux(csv, csv.replace("_flux.csv", "_flux.png"))
        print("wrote", csv.replace("_flux.csv", "_flux.png"))
    for pvd in glob.glob(os.path.join(out_dir, "*.pvd")):
        frames = vti.read_pvd(pvd)
        if frames:
            last = os.path.join(out_dir, frames[-1][1])
            png = pvd.replace(".pvd", "_velocity.png")
            plot_velocity(last, png)
            print("wrote", png)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/quickstart")
