#!/usr/bin/python3
"""Picture of a thermal run: the mud's temperature on the plane x = const through the fracture
mouth, with the grains cut by that plane (outlined; activated grains filled).

Usage:  /usr/bin/python3 tools/plots/thermal_case.py RUN_FOLDER [X_MM] [OUT.png]
RUN_FOLDER holds a run's <name>_fluid_*.vti and <name>_grains_*.vtp; the last of each is drawn.
"""
import glob
import os
import sys
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import vti  # noqa: E402


def read_vtp_points(path):
    """Points and point data of a bridgelb particle frame (compressed binary VTK XML)."""
    root = ET.parse(path).getroot()
    header_type = root.get("header_type", "UInt32")
    compressor = root.get("compressor")
    piece = root.find("PolyData/Piece")
    out = {}
    pts = piece.find("Points/DataArray")
    raw = vti._decode(pts.text or "", header_type, compressor)
    out["points"] = np.frombuffer(raw, dtype=vti._DTYPES[pts.get("type")]).reshape(-1, 3)
    for da in piece.find("PointData").iter("DataArray"):
        raw = vti._decode(da.text or "", header_type, compressor)
        a = np.frombuffer(raw, dtype=vti._DTYPES[da.get("type")])
        nc = int(da.get("NumberOfComponents", "1"))
        out[da.get("Name")] = a.reshape(-1, nc) if nc > 1 else a
    return out


def main():
    run = sys.argv[1]
    x_mm = float(sys.argv[2]) if len(sys.argv) > 2 else None
    png = sys.argv[3] if len(sys.argv) > 3 else "thermal-case.png"
    fluid = sorted(glob.glob(os.path.join(run, "*_fluid_*.vti")))[-1]
    grains = sorted(glob.glob(os.path.join(run, "*_grains_*.vtp")))[-1]
    d = vti.read_vti(fluid)
    T = d["fields"]["temperature [K]"]
    flag = d["fields"]["cell_flag"]
    h, o = d["spacing"], d["origin"]
    i = d["nx"] // 2 if x_mm is None else int(round((x_mm * 1e-3 - o[0]) / h - 0.5))
    xc = o[0] + (i + 0.5) * h
    sl = np.where(flag[:, :, i] == 0, T[:, :, i], np.nan)  # (z, y)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ext = [o[1] * 1e3, (o[1] + d["ny"] * h) * 1e3, o[2] * 1e3, (o[2] + d["nz"] * h) * 1e3]
    im = ax.imshow(sl, origin="lower", extent=ext, cmap="inferno", aspect="equal")
    fig.colorbar(im, ax=ax, label="mud temperature [K]")
    p = read_vtp_points(grains)
    r = p["radius"]
    act = p.get("activated", np.zeros(len(r)))
    for (gx, gy, gz), rr, a in zip(p["points"], r, act):
        dx = abs(gx - xc)
        if dx < rr:
            rc = np.sqrt(rr * rr - dx * dx) * 1e3
            ax.add_patch(plt.Circle((gy * 1e3, gz * 1e3), rc, fill=bool(a), ec="cyan", fc="cyan",
                                    alpha=0.6 if a else 1.0, lw=1.2))
    meta = d["meta"]
    ax.set_xlabel("y [mm] (into the fracture)")
    ax.set_ylabel("z [mm] (across the aperture)")
    ax.set_title(f"x = {xc * 1e3:.2f} mm, t = {float(meta.get('time [s]', 'nan')):.3f} s "
                 f"(grains outlined; filled: activated)")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    print("wrote", png)


if __name__ == "__main__":
    main()
