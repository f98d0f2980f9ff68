#!/usr/bin/python3
"""Plots of the IBM validation series: /usr/bin/python3 tools/plots/ibm.py CSV_DIR OUT_DIR.
Reads ibm-sphere-array-drag.csv, ibm-marker-slip.csv, ibm-momentum-balance.csv (those present)
written by `bridgelb validate` with BRIDGELB_VALIDATION_OUT=CSV_DIR; writes OUT_DIR/ibm-*.png."""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def read(path):
    return np.genfromtxt(path, delimiter=",", names=True)


def main(src, out):
    os.makedirs(out, exist_ok=True)
    p = os.path.join(src, "ibm-sphere-array-drag.csv")
    if os.path.exists(p):
        d = read(p)
        fig, ax = plt.subplots(figsize=(5, 3.5))
        for dn in sorted(set(d["d_nominal"])):
            m = d["d_nominal"] == dn
            ax.plot(d["c"][m], d["K"][m], "o-", label=f"IBM, d ≈ {dn:.0f} dx")
        m = d["d_nominal"] == d["d_nominal"][0]
        ax.plot(d["c"][m], d["K_ZickHomsy"][m], "k*", ms=10, label="Zick & Homsy 1982")
        ax.set_xlabel("solid fraction c")
        ax.set_ylabel("K = F / (6π μ a U)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(out, "ibm-sphere-array-drag.png"), dpi=120)
    p = os.path.join(src, "ibm-marker-slip.csv")
    if os.path.exists(p):
        d = read(p)
        fig, ax = plt.subplots(figsize=(4, 3))
        ax.semilogy(d["sweeps"], d["slip_rms_over_U"], "o-")
        ax.set_xlabel("forcing sweeps N_s")
        ax.set_ylabel("rms marker slip / U")
        ax.set_xticks(d["sweeps"])
        fig.tight_layout()
        fig.savefig(os.path.join(out, "ibm-marker-slip.png"), dpi=120)
    p = os.path.join(src, "ibm-momentum-balance.csv")
    if os.path.exists(p):
        d = read(p)
        fig, ax = plt.subplots(figsize=(5, 3.5))
        ax.semilogy(d["step"], np.maximum(d["rel_drift"], 1e-17), "-")
        ax.axhline(1e-8, color="r", ls="--", label="gate 1e-8")
        ax.set_xlabel("step")
        ax.set_ylabel("|P(t) − P(0)| / |P(0)|")
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(out, "ibm-momentum-balance.png"), dpi=120)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
