#!/usr/bin/env python3
"""Compares the particle frames of two DEM runs (their .pvd series) grain by grain (by id).

Usage: compare_dem_frames.py RUN_A.pvd RUN_B.pvd [--max-step-dx M --until T]
A frame may be one .vtp or a .pvtp joining one piece per MPI rank.
Prints, per frame: time, grain counts, max |x_a - x_b| (m), max |v_a - v_b| (m/s).
With --max-dx M: exit 1 when a frame at t <= --until differs by more than M in position, or
when any frame's grain count or id set differs, or (a coupled run's grain frames) a frame at
t <= --until labels a grain's cluster or bridge otherwise. Uses /usr/bin/python3 (vtk, numpy)."""
import argparse
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def frames(pvd):
    root = ET.parse(pvd).getroot()
    base = os.path.dirname(pvd)
    out = []
    for d in root.iter("DataSet"):
        name = d.get("file")
        if d.get("part", "0") in ("0", "1") and ("particles" in name or "_grains_" in name):
            out.append((float(d.get("timestep")), os.path.join(base, d.get("file"))))
    return out


def read(path):
    # A run on MPI ranks lists .pvtp frames (one piece per rank), read as one data set as
    # ParaView reads them.
    r = vtk.vtkXMLPPolyDataReader() if path.endswith(".pvtp") else vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    pd = r.GetOutput()
    x = vtk_to_numpy(pd.GetPoints().GetData()) if pd.GetNumberOfPoints() else np.zeros((0, 3))
    ids = vtk_to_numpy(pd.GetPointData().GetArray("id")) if pd.GetNumberOfPoints() else np.zeros(0)
    v = vtk_to_numpy(pd.GetPointData().GetArray("velocity")) if pd.GetNumberOfPoints() else np.zeros((0, 3))
    o = np.argsort(ids)
    # A coupled run's labels: the cluster and the bridge of each grain (-1: none).
    labels = {}
    for name in ("cluster", "bridge"):
        a = pd.GetPointData().GetArray(name)
        if a is not None:
            labels[name] = vtk_to_numpy(a)[o]
    return ids[o], x[o], v[o], labels


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--max-dx", type=float, default=None)
    ap.add_argument("--until", type=float, default=float("inf"))
    args = ap.parse_args()
    fa, fb = frames(args.a), frames(args.b)
    ok = len(fa) == len(fb)
    if not ok:
        print(f"frame counts differ: {len(fa)} and {len(fb)}")
    for (ta, pa), (tb, pb) in zip(fa, fb):
        ia, xa, va, la = read(pa)
        ib, xb, vb, lb = read(pb)
        if len(ia) != len(ib) or (ia != ib).any():
            print(f"t = {ta:.6g} s: grains differ ({len(ia)} and {len(ib)})")
            ok = False
            continue
        dx = float(np.abs(xa - xb).max()) if len(ia) else 0.0
        dv = float(np.abs(va - vb).max()) if len(ia) else 0.0
        both = "bridge" in la and "bridge" in lb
        bridged = f"{int((la['bridge'] >= 0).sum())}/{int((lb['bridge'] >= 0).sum())}" if both else ""
        print(f"t = {ta:.6g} s  grains {len(ia)}  max|dx| = {dx:.3e} m  max|dv| = {dv:.3e} m/s"
              + (f"  in bridges {bridged}" if both else ""))
        if args.max_dx is not None and ta <= args.until and dx > args.max_dx:
            print(f"  exceeds {args.max_dx:.3e} m")
            ok = False
        for name in sorted(set(la) & set(lb)):
            if args.max_dx is not None and ta <= args.until and (la[name] != lb[name]).any():
                print(f"  the grains' {name} labels differ")
                ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
