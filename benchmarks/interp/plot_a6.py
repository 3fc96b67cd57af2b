#!/usr/bin/env python3
"""Plot the local conservation error (A6) per cell from tfsi_interp_ec_study dumps.

  TFSI_INTERP_A6_DUMP=DIR/tet_bbox tfsi_interp_ec_study MESH/tet 8 4 2 1 0.5
  TFSI_INTERP_WEIGHTS=volume_scaled TFSI_INTERP_A6_DUMP=DIR/tet_vs tfsi_interp_ec_study MESH/tet 16 8 4 2 1 0.5
  (the same for poly), then  plot_a6.py DIR OUT.png

Each dump DIR/{mesh}_{bbox|vs}_r{ratio}.bin holds int64 n, then n doubles each of x, y, z, e (A6),
E(C)/V(C), the voxel term, boundary flag (bounding box on a face of the cube), wall distance.
"""
import glob
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def load(fn):
    with open(fn, "rb") as f:
        n = int(np.frombuffer(f.read(8), dtype=np.int64)[0])
        a = np.frombuffer(f.read(8 * 8 * n), dtype=np.float64).reshape(8, n)
    return dict(x=a[0], y=a[1], z=a[2], e=a[3], t1=a[4], t2=a[5], bnd=a[6] > 0.5, d=a[7])


def main():
    d, out = sys.argv[1], sys.argv[2]
    runs = {}
    for fn in glob.glob(os.path.join(d, "*_r*.bin")):
        m = re.match(r"(tet|poly)_(bbox|vs)_r([0-9.]+)\.bin", os.path.basename(fn))
        if m:
            runs[(m.group(1), m.group(2), float(m.group(3)))] = fn
    label = {"bbox": "(38)", "vs": "volume_scaled"}
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.9))

    # (a) histograms at ratio 1, boundary and interior cells.
    bins = np.logspace(-6, 1, 71)
    for (mesh, wt, col) in [("tet", "bbox", "C0"), ("poly", "bbox", "C1"), ("tet", "vs", "C2"), ("poly", "vs", "C3")]:
        fn = runs.get((mesh, wt, 1.0))
        if not fn:
            continue
        r = load(fn)
        a = np.abs(r["e"])
        for sel, ls, nm in [(~r["bnd"], "-", "interior"), (r["bnd"], ":", "boundary")]:
            h, _ = np.histogram(np.maximum(a[sel], 1e-6), bins=bins)
            ax[0].step(bins[:-1], h / max(sel.sum(), 1), where="post", color=col, ls=ls,
                       label=f"{mesh} {label[wt]}, {nm}")
    ax[0].set_xscale("log")
    ax[0].axvline(0.01, color="k", lw=0.6)
    ax[0].text(0.011, ax[0].get_ylim()[1] * 0.92, "paper: max ~1 %", fontsize=7)
    ax[0].set_xlabel("|A6| per cell, dx_pMesh/dx_CFD = 1")
    ax[0].set_ylabel("fraction of cells")
    ax[0].legend(fontsize=6, loc="upper left")
    ax[0].set_title("(a) distribution of |A6|", fontsize=9)

    # (b) max |A6| against the ratio, boundary and interior cells.
    for (mesh, wt, col) in [("tet", "bbox", "C0"), ("poly", "bbox", "C1"), ("tet", "vs", "C2"), ("poly", "vs", "C3")]:
        rs = sorted(k[2] for k in runs if k[0] == mesh and k[1] == wt)
        if not rs:
            continue
        mb, mi = [], []
        for q in rs:
            r = load(runs[(mesh, wt, q)])
            a = np.abs(r["e"])
            mb.append(a[r["bnd"]].max())
            mi.append(a[~r["bnd"]].max())
        ax[1].loglog(rs, mi, "-o", color=col, ms=3, label=f"{mesh} {label[wt]}, interior")
        ax[1].loglog(rs, mb, ":s", color=col, ms=3, label=f"{mesh} {label[wt]}, boundary")
    ax[1].axhline(0.01, color="k", lw=0.6)
    ax[1].set_xlabel("dx_pMesh / dx_CFD")
    ax[1].set_ylabel("max |A6|")
    ax[1].legend(fontsize=6, ncol=2, loc="lower left")
    ax[1].set_title("(b) largest |A6|, interior vs boundary cells", fontsize=9)

    # (c) mean and 99th percentile of |A6| against the distance of the cell centre from the nearest face
    # of the cube, in units of dx_CFD (55), ratio 1.
    dx = {"tet": 0.012046, "poly": 0.026071}  # dx_CFD (55) of the benchmark meshes (tet 0.02, poly dual of 0.025)
    for (mesh, wt, col) in [("tet", "bbox", "C0"), ("poly", "bbox", "C1"), ("tet", "vs", "C2"), ("poly", "vs", "C3")]:
        fn = runs.get((mesh, wt, 1.0))
        if not fn:
            continue
        r = load(fn)
        a, q = np.abs(r["e"]), r["d"] / dx[mesh]
        edges = np.arange(0.0, 8.01, 0.5)
        k = np.digitize(q, edges) - 1
        mids, mean, p99 = [], [], []
        for b in range(len(edges) - 1):
            sel = k == b
            if sel.sum() < 20:
                continue
            mids.append(0.5 * (edges[b] + edges[b + 1]))
            mean.append(a[sel].mean())
            p99.append(np.percentile(a[sel], 99))
        ax[2].semilogy(mids, mean, "-", color=col, label=f"{mesh} {label[wt]}, mean")
        ax[2].semilogy(mids, p99, "--", color=col, label=f"{mesh} {label[wt]}, 99th pct")
    ax[2].axhline(0.01, color="k", lw=0.6)
    ax[2].set_xlabel("distance of the cell centre from the wall / dx_CFD")
    ax[2].set_ylabel("|A6|, ratio 1")
    ax[2].legend(fontsize=6, ncol=2, loc="lower right")
    ax[2].set_title("(c) |A6| against the distance from the wall", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=72)


if __name__ == "__main__":
    main()
